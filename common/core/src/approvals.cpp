#include "cdemo/core/approvals.hpp"

#include <cstdio>
#include <string>

namespace cdemo::core {

ApprovalDatabase::ApprovalDatabase(const DecisionConfig& config) : config_(config) {
  config_.validate();
  for (int a = 0; a < 2; ++a) action_.emplace_back(DecisionPoint::kAction, config_);
  for (int s = 0; s < config_.slot_count; ++s) {
    direction_.emplace_back(DecisionPoint::kDribbleDirection, config_);
  }
}

Result<void> ApprovalDatabase::apply(const Correction& approval) {
  if (!approval.live || approval.kind != CorrectionKind::kApproval) {
    erase(approval.id);
    return ok_result();
  }
  std::size_t index = 0;
  if (approval.point == DecisionPoint::kAction) {
    index = approval.choice.action == Action::kDribble ? 1 : 0;
  } else {
    if (approval.choice.slot < 0 || approval.choice.slot >= config_.slot_count) {
      return Error{"approval " + std::to_string(approval.id) + ": slot " +
                   std::to_string(approval.choice.slot) + " is outside [0, " +
                   std::to_string(config_.slot_count - 1) + "]"};
    }
    index = static_cast<std::size_t>(approval.choice.slot);
  }
  auto& target = buckets(approval.point)[index];
  if (auto upserted = target.upsert(approval); !upserted) return upserted;
  // The same id in another bucket (a version of it with another choice) goes.
  if (auto it = where_.find(approval.id); it != where_.end()) {
    const Bucket old = it->second;
    if (old.point != approval.point || old.index != index) {
      (void)buckets(old.point)[old.index].erase(approval.id);
    }
  }
  where_[approval.id] = Bucket{approval.point, index};
  return ok_result();
}

bool ApprovalDatabase::erase(std::uint64_t id) {
  const auto it = where_.find(id);
  if (it == where_.end()) return false;
  (void)buckets(it->second.point)[it->second.index].erase(id);
  where_.erase(it);
  return true;
}

void ApprovalDatabase::clear() {
  for (auto& index : action_) index.clear();
  for (auto& index : direction_) index.clear();
  where_.clear();
}

std::size_t ApprovalDatabase::size(DecisionPoint point) const {
  std::size_t n = 0;
  for (const auto& index : buckets(point)) n += index.size();
  return n;
}

std::optional<Match> ApprovalDatabase::nearest_disagreeing(DecisionPoint point,
                                                           const ObservedState& state,
                                                           const Choice& choice) const {
  const std::size_t own = point == DecisionPoint::kAction
                              ? (choice.action == Action::kDribble ? 1U : 0U)
                              : static_cast<std::size_t>(choice.slot);
  std::optional<Match> best;
  const auto& all = buckets(point);
  for (std::size_t b = 0; b < all.size(); ++b) {
    if (b == own || all[b].empty()) continue;
    auto match = all[b].best_match(state);
    if (!match) continue;
    if (!best || match->similarity > best->similarity ||
        (match->similarity == best->similarity && match->correction_id < best->correction_id)) {
      best = match;
    }
  }
  return best;
}

Decision apply_approval_veto(Decision decision, const ObservedState& state,
                             const ApprovalLookup* approvals) {
  if (approvals == nullptr || decision.source != DecisionSource::kCorrection ||
      !decision.best_match) {
    return decision;
  }
  const auto approval =
      approvals->nearest_disagreeing(decision.point, state, decision.best_match->choice);
  if (!approval) return decision;  // every approval agrees with the correction
  // Ties go to the approval: a correction fires only where it is strictly closer.
  if (approval->similarity < decision.best_match->similarity) return decision;
  char text[160];
  std::snprintf(text, sizeof text,
                "correction %llu (similarity %.3f) is no closer than approval %llu (%.3f) of %s "
                "(approval veto); hand-coded choice",
                static_cast<unsigned long long>(decision.best_match->correction_id),
                decision.best_match->similarity,
                static_cast<unsigned long long>(approval->correction_id), approval->similarity,
                describe(decision.point, approval->choice).c_str());
  decision.final_choice = decision.hand_coded;
  decision.source = DecisionSource::kHandCoded;
  decision.reason = text;
  return decision;
}

}  // namespace cdemo::core
