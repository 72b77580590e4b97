#include "cdemo/store/change_logic.hpp"

namespace cdemo::store::logic {

RequestKey request_key(const ChangeRequest& r) {
  return {r.incarnation, r.incarnation != 0 ? 0U : r.client_id, r.request_id};
}

namespace {

// The next version of `c`, made now by the request's teacher (or c's when none).
core::Correction next_version(const core::Correction& c, const ChangeRequest& r,
                              std::int64_t created) {
  core::Correction next = c;
  next.version += 1;
  next.created_ns = created;
  next.teacher = r.teacher.empty() ? next.teacher : r.teacher;
  return next;
}

core::Correction added(const ChangeRequest& r, BatchView& view, std::int64_t created) {
  core::Correction c;
  c.id = view.take_id();
  c.point = r.point;
  c.state = r.state;
  c.choice = r.choice;
  if (c.point == core::DecisionPoint::kAction) {
    c.choice.slot = -1;
  } else {
    c.choice.action = core::Action::kDribble;
  }
  c.kind = r.kind;
  c.author_robot = r.author_robot;
  c.teacher = r.teacher;
  c.created_ns = created;
  c.version = 1;
  c.live = true;
  return c;
}

// The target of a supersede or retract: its newest version, which must be live and,
// when the request names one, at the revision it names.
std::optional<core::Correction> live_target(const ChangeRequest& r, const BatchView& view,
                                            std::string& reason) {
  auto current = view.newest(r.target_id);
  if (!current) {
    reason = "target_id: no correction " + std::to_string(r.target_id);
  } else if (!current->live) {
    reason = "target_id: correction " + std::to_string(r.target_id) + " is retracted";
  } else if (r.target_revision != 0 && r.target_revision != current->revision) {
    reason = "target_revision: correction " + std::to_string(r.target_id) + " is at revision " +
             std::to_string(current->revision) + ", not " + std::to_string(r.target_revision);
  }
  if (!reason.empty()) return std::nullopt;
  return current;
}

std::vector<core::Correction> superseded(const ChangeRequest& r, const BatchView& view,
                                         std::int64_t created, std::string& reason) {
  const auto current = live_target(r, view, reason);
  if (!current) return {};
  if (current->kind == core::CorrectionKind::kApproval) {
    // An approval says the proposal was right where it was given; another choice there
    // is a correction, taught as one (and the approval retracted if it was wrong).
    reason = "target_id: " + std::to_string(r.target_id) +
             " is an approval, which keeps its choice: retract it, or add a correction";
    return {};
  }
  core::Correction c = next_version(*current, r, created);
  core::Choice choice = r.choice;
  if (c.point == core::DecisionPoint::kAction) {
    choice.slot = -1;
  } else if (choice.slot < 0) {
    reason = "choice.slot: a dribble_direction correction needs a slot in [0, " +
             std::to_string(view.config().slot_count - 1) + "]";
    return {};
  } else {
    choice.action = core::Action::kDribble;
  }
  if (choice == c.choice) {
    reason = "choice: correction " + std::to_string(c.id) + " already says " +
             core::describe(c.point, choice);
    return {};
  }
  c.choice = choice;
  return {std::move(c)};
}

std::vector<core::Correction> retracted(const ChangeRequest& r, const BatchView& view,
                                        std::int64_t created, std::string& reason) {
  const auto current = live_target(r, view, reason);
  if (!current) return {};
  core::Correction c = next_version(*current, r, created);
  c.live = false;
  return {std::move(c)};
}

// One change that makes the live set what it was at target_revision: every id live
// then gets its choice of then back (live again if retracted since), every id live
// now but not then is retracted. Only the ids that change are read in full.
std::vector<core::Correction> reverted(const ChangeRequest& r, const BatchView& view,
                                       std::int64_t created, std::string& reason) {
  if (r.target_revision > view.revision()) {
    reason = "target_revision: " + std::to_string(r.target_revision) +
             " is after the current revision " + std::to_string(view.revision());
    return {};
  }
  const auto then = view.live_set_at(r.target_revision);
  std::vector<core::Correction> versions;
  for (std::uint64_t id = 1; id < view.next_id(); ++id) {
    const auto now = view.live_choice(id);
    if (!now) continue;
    const auto [live_now, choice_now] = *now;
    const auto past = then.find(id);
    if (past != then.end()) {
      if (live_now && choice_now == past->second.choice) continue;
      core::Correction c = next_version(*view.newest(id), r, created);
      c.live = true;
      c.choice = past->second.choice;
      versions.push_back(std::move(c));
    } else if (live_now) {
      core::Correction c = next_version(*view.newest(id), r, created);
      c.live = false;
      versions.push_back(std::move(c));
    }
  }
  return versions;
}

}  // namespace

std::vector<core::Correction> versions_for(const ChangeRequest& r, BatchView& view,
                                           std::int64_t created_ns, std::string& reason) {
  if (auto valid = validate_request(r, view.config()); !valid) {
    reason = valid.error().message;
    return {};
  }
  switch (r.op) {
    case ChangeOp::kAdd:
      return {added(r, view, created_ns)};
    case ChangeOp::kSupersede:
      return superseded(r, view, created_ns, reason);
    case ChangeOp::kRetract:
      return retracted(r, view, created_ns, reason);
    case ChangeOp::kRevert:
      return reverted(r, view, created_ns, reason);
  }
  reason = "op: unknown operation";
  return {};
}

bool BatchRequests::answer_repeat(const ChangeRequest& r, std::size_t i,
                                  std::vector<ChangeOutcome>& outcomes) {
  const auto key = request_key(r);
  if (auto b = seen_.find(key); b != seen_.end()) {
    const auto& original = outcomes[b->second];
    ChangeOutcome& out = outcomes[i];
    out = original;
    out.versions.clear();
    if (original.status == ChangeOutcome::Status::kCommitted) {
      out.status = ChangeOutcome::Status::kDuplicate;
    }
    return true;
  }
  seen_[key] = i;
  return false;
}

void count_version(StoreCounters& n, const core::Correction* before, const core::Correction& v) {
  if (v.kind == core::CorrectionKind::kApproval) {  // counted apart from the corrections
    if (before == nullptr) ++n.approvals;
    if (before != nullptr && before->live) --n.live_approvals;
    if (v.live) ++n.live_approvals;
    return;
  }
  if (before == nullptr) {
    ++n.corrections;
  } else if (before->live) {
    (before->point == core::DecisionPoint::kAction ? n.live_action : n.live_dribble) -= 1;
  }
  if (v.live) (v.point == core::DecisionPoint::kAction ? n.live_action : n.live_dribble) += 1;
}

void committed(ChangeOutcome& out, const ChangeRequest& r, std::uint64_t revision,
               std::vector<core::Correction> versions, std::vector<std::uint64_t> conflicts) {
  out.status = ChangeOutcome::Status::kCommitted;
  out.revision = revision;
  if (!versions.empty()) out.correction_id = versions.back().id;
  if (r.op == ChangeOp::kAdd || r.op == ChangeOp::kSupersede) out.conflicts = std::move(conflicts);
  out.versions = std::move(versions);
}

}  // namespace cdemo::store::logic
