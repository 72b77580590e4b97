#include "cdemo/station/station_model.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "cdemo/core/reuse.hpp"

namespace cdemo::station {
namespace {

constexpr std::size_t kRememberedRequests = 4096;
constexpr std::size_t kTrialsPerRobot = 50;
// Robots republish every second; a copy this long after our answer means it was lost.
constexpr std::uint64_t kResendAfterNs = 1'500'000'000ULL;
// Keys held from one paste; more are counted, not kept.
constexpr std::size_t kMaxHeldKeys = 1000;
// Log lines PgUp / PgDn move by.
constexpr std::size_t kLogScrollStep = 2;

bool same_state(const core::ObservedState& a, const core::ObservedState& b) {
  return a.slot_dist == b.slot_dist && a.goal_flags == b.goal_flags &&
         a.goal_angle == b.goal_angle && a.goal_dist == b.goal_dist;
}

// "u u q y", cut with " ..." after about `width` characters.
std::string key_labels(const std::vector<KeyPress>& keys, std::size_t width) {
  std::string out;
  for (const auto& key : keys) {
    if (out.size() + key.label.size() + 1 > width) return out + " ...";
    out += (out.empty() ? "" : " ") + key.label;
  }
  return out;
}

std::string seconds_text(double seconds) {
  char buffer[32];
  const int whole = static_cast<int>(seconds);
  std::snprintf(buffer, sizeof buffer, "%d:%02d", whole / 60, whole % 60);
  return buffer;
}

core::DecisionConfig config_of(int slot_count) {
  core::DecisionConfig config;
  config.slot_count = std::max(1, slot_count);
  return config;
}

}  // namespace

bool RequestView::offers(int slot) const {
  return std::find(offered_slots.begin(), offered_slots.end(), slot) != offered_slots.end();
}

std::string describe(const Answer& answer, core::DecisionPoint point) {
  if (!answer.revise) return "approve";
  return "revise to " + core::describe(point, answer.revised);
}

std::string request_name(std::uint32_t robot_id, std::uint64_t request_id) {
  return "R" + std::to_string(robot_id) + " #" + std::to_string(request_id & 0xFFFFFFFFULL);
}

StationModel::StationModel(std::string teacher_id, int slot_count, std::size_t log_capacity)
    : teacher_id_(std::move(teacher_id)),
      slot_count_(slot_count),
      log_capacity_(log_capacity),
      similarity_(config_of(slot_count)) {
  if (teacher_id_.empty()) throw std::invalid_argument("StationModel: teacher id is empty");
  if (slot_count_ < 1) throw std::invalid_argument("StationModel: slot_count must be >= 1");
  if (log_capacity_ == 0) throw std::invalid_argument("StationModel: log_capacity must be > 0");
}

void StationModel::set_decision_config(const core::DecisionConfig& config) {
  similarity_ = core::StateSimilarity(config);
}

const AnswerResult* StationModel::last_answer(std::uint32_t robot_id) const {
  const auto it = answers_.find(robot_id);
  return it == answers_.end() ? nullptr : &it->second;
}

void StationModel::note_answer(const Answer& answer, const RequestView& request) {
  AnswerResult& noted = answers_[answer.robot_id];
  noted = AnswerResult{};
  noted.request_id = answer.request_id;
  noted.point = request.point;
  noted.choice = answer.revise ? answer.revised : request.proposal;
  noted.revised = answer.revise;
  if (const auto robot = robots_.find(answer.robot_id); robot != robots_.end()) {
    noted.trial = robot->second.trial;
    noted.fouls_at_answer = robot->second.trial_fouls;
  }
}

// A result once known is logged; "then R9 #18" may still give way to a foul the robot's
// status reports late (status and requests come on different topics).
void StationModel::set_result(std::uint32_t robot_id, std::string result, std::string short_result,
                              bool final, std::uint64_t now_ns) {
  const auto it = answers_.find(robot_id);
  if (it == answers_.end() || it->second.final) return;
  if (!final && !it->second.result.empty()) return;
  AnswerResult& noted = it->second;
  noted.result = std::move(result);
  noted.short_result = std::move(short_result);
  noted.final = final;
  log(request_name(robot_id, noted.request_id) + " " + core::describe(noted.point, noted.choice) +
          (noted.revised ? " (your revision)" : " (approved)") + ": " + noted.result,
      now_ns, final && noted.short_result != "goal");
}

void StationModel::result_from_status(const RobotView& robot) {
  const auto it = answers_.find(robot.robot_id);
  if (it == answers_.end() || it->second.final) return;
  AnswerResult& noted = it->second;
  if (robot.trial == noted.trial && robot.trial_fouls > noted.fouls_at_answer) {
    set_result(robot.robot_id, "foul, ball replaced", "foul", true, 0);
    return;
  }
  // Ask mode: once the status has shown the answer as the robot's last decision, a
  // later decision by anything but the teacher was taken alone, and what follows it
  // (a foul, the trial's end) is not this answer's doing (issue 25: it was credited to
  // it). A status from before the answer cannot end it: it must first show the answer.
  if (robot.last_decider == core::to_string(core::DecisionSource::kTeacher)) {
    noted.applied = true;
  } else if (noted.applied && !robot.last_decider.empty()) {
    set_result(robot.robot_id,
               "then decided alone: " + robot.last_decision + " (" + robot.last_decider + ")",
               "alone", true, 0);
  }
}

std::optional<Repeat> StationModel::answered_before(const RequestView& request) const {
  std::optional<Repeat> best;
  for (const auto& entry : history_) {
    const CorrectionView& c = entry.correction;
    if (!c.live || c.point != request.point ||
        c.state.slot_dist.size() != request.state.slot_dist.size()) {
      continue;
    }
    const double similarity = similarity_.similarity(request.state, c.state);
    if (similarity > request.tau && (!best || similarity > best->similarity)) {
      best = Repeat{c.id, c.choice, similarity};
    }
  }
  return best;
}

void StationModel::update_robot(const RobotView& robot) {
  result_from_status(robot);
  const auto before = robots_.find(robot.robot_id);
  const bool inserted = before == robots_.end();
  const bool was_finished = !inserted && finished(before->second);
  robots_.insert_or_assign(robot.robot_id, robot);
  if (inserted) log("robot " + std::to_string(robot.robot_id) + " joined (" + robot.mode + ")", 0);
  if (finished(robot) && !was_finished) {
    log("robot " + std::to_string(robot.robot_id) + " finished its trials", 0);
    drop_requests_of(robot.robot_id, "finished", 0);
  }
}

void StationModel::set_robot_alive(std::uint32_t robot_id, bool alive) {
  auto it = robots_.find(robot_id);
  if (it == robots_.end() || it->second.alive == alive) return;
  it->second.alive = alive;
  if (finished(it->second)) return;  // a finished robot leaving is not lost
  log("robot " + std::to_string(robot_id) + (alive ? " is back" : " lost (liveliness lapsed)"), 0,
      !alive);
  if (!alive) drop_requests_of(robot_id, "lost", 0);
}

void StationModel::add_trial(const TrialView& trial, std::uint64_t now_ns) {
  if (const AnswerResult* noted = last_answer(trial.robot_id);
      noted != nullptr && noted->trial == trial.trial && noted->result.empty()) {
    set_result(trial.robot_id,
               "trial " + std::to_string(trial.trial + 1) + " ended: " + trial.outcome + " in " +
                   seconds_text(trial.time_s),
               trial.outcome, true, now_ns);
  }
  auto& list = trials_[trial.robot_id];
  list.push_back(trial);
  if (list.size() > kTrialsPerRobot) list.erase(list.begin());
  log("R" + std::to_string(trial.robot_id) + " trial " + std::to_string(trial.trial + 1) + ": " +
          trial.outcome + " in " + seconds_text(trial.time_s) +
          (trial.fouls > 0 ? ", " + std::to_string(trial.fouls) + " foul(s)" : ""),
      now_ns, trial.outcome != "goal");
}

const std::vector<TrialView>& StationModel::trials(std::uint32_t robot_id) const {
  static const std::vector<TrialView> kNone;
  const auto it = trials_.find(robot_id);
  return it == trials_.end() ? kNone : it->second;
}

void StationModel::remember(std::uint32_t robot_id, std::uint64_t request_id) {
  if (!done_.insert({robot_id, request_id}).second) return;
  done_order_.emplace_back(robot_id, request_id);
  while (done_order_.size() > kRememberedRequests) {
    done_.erase(done_order_.front());
    sent_.erase(done_order_.front());
    done_order_.pop_front();
  }
}

std::vector<Answer> StationModel::take_resends() {
  std::vector<Answer> out;
  out.swap(resends_);
  return out;
}

void StationModel::drop_requests_of(std::uint32_t robot_id, const std::string& why,
                                    std::uint64_t now_ns) {
  std::vector<std::uint64_t> gone;
  for (const auto& request : queue_) {
    if (request.robot_id == robot_id) gone.push_back(request.request_id);
  }
  for (const auto id : gone) {
    remove_request(robot_id, id);
    // A lost robot may be back in a moment and still waiting: its republished request
    // is queued again then. A finished one asks no more.
    if (why == "finished") remember(robot_id, id);
    ++stats_.dropped;
    log(request_name(robot_id, id) + ": dropped, robot " + why, now_ns, true);
  }
}

bool StationModel::add_request(const RequestView& request, std::uint64_t now_ns) {
  const RequestKey key{request.robot_id, request.request_id};
  if (done_.count(key) != 0) {
    // A republished copy of one dealt with here. Still asked well after our answer
    // (copies in flight when we answered are not that): the answer was lost, so it goes
    // out again.
    auto sent = sent_.find(key);
    if (sent != sent_.end() && now_ns > sent->second.second + kResendAfterNs) {
      resends_.push_back(sent->second.first);
      sent->second.second = now_ns;
      log(request_name(request.robot_id, request.request_id) +
              ": the robot still asks; answer sent again",
          now_ns, true);
    }
    return true;
  }
  for (const auto& queued : queue_) {
    if (queued.robot_id == request.robot_id && queued.request_id == request.request_id) {
      return true;
    }
  }
  if (request.deadline_ns <= now_ns) {
    log(request_name(request.robot_id, request.request_id) + " arrived after its deadline", now_ns,
        true);
    return false;
  }
  const auto robot = robots_.find(request.robot_id);
  if (robot != robots_.end() && finished(robot->second)) return false;
  if (const AnswerResult* noted = last_answer(request.robot_id);
      noted != nullptr && noted->request_id != request.request_id) {
    const std::string next = request_name(request.robot_id, request.request_id);
    set_result(request.robot_id,
               "then " + next + " (" + std::string(core::to_string(request.point)) + ")",
               "then #" + std::to_string(request.request_id & 0xFFFFFFFFULL), false, now_ns);
  }
  queue_.push_back(request);
  if (queue_.size() == 1) select(0);
  if (const auto repeat = answered_before(request)) {
    log(request_name(request.robot_id, request.request_id) + ": you answered " +
            core::describe(request.point, repeat->choice) + " here before (#" +
            std::to_string(repeat->correction_id) + ")",
        now_ns, true);
  }
  return true;
}

std::size_t StationModel::expire(std::uint64_t now_ns) {
  const RequestView* before = selected();
  const std::uint64_t keep_robot = before != nullptr ? before->robot_id : 0;
  const std::uint64_t keep_request = before != nullptr ? before->request_id : 0;
  std::size_t dropped = 0;
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (it->deadline_ns <= now_ns) {
      log(request_name(it->robot_id, it->request_id) + " " +
              std::string(core::to_string(it->point)) + ": deadline passed, robot went on alone",
          now_ns, true);
      remember(it->robot_id, it->request_id);
      ++stats_.expired;
      it = queue_.erase(it);
      ++dropped;
    } else {
      ++it;
    }
  }
  if (dropped > 0) {
    // Keep the teacher on the request they were looking at when it is still there.
    std::optional<std::size_t> index;
    for (std::size_t i = 0; i < queue_.size(); ++i) {
      if (queue_[i].robot_id == keep_robot && queue_[i].request_id == keep_request) index = i;
    }
    if (index) {
      selected_ = *index;
    } else {
      select(0);
    }
  }
  return dropped;
}

void StationModel::update_store(const StoreView& store) {
  if (store_.seen && store_.reachable != store.reachable) {
    log(store.reachable ? "store reachable again" : "store unreachable", 0, !store.reachable);
  }
  store_ = store;
}

HistoryEntry* StationModel::history_entry(std::uint64_t id) {
  for (auto& entry : history_) {
    if (entry.correction.id == id) return &entry;
  }
  return nullptr;
}

void StationModel::update_correction(const CorrectionView& correction) {
  const auto known = corrections_.find(correction.id);
  if (known != corrections_.end() && known->second.revision > correction.revision) return;
  corrections_[correction.id] = correction;
  if (correction.teacher != teacher_id_) return;
  HistoryEntry* entry = history_entry(correction.id);
  if (entry == nullptr) {
    // In id order, whatever order the corrections arrive in (the stream, a catch-up
    // and this station's own acknowledgements interleave), so that the list and its
    // cursor mean the same thing to the teacher every time.
    const auto at = std::lower_bound(
        history_.begin(), history_.end(), correction.id,
        [](const HistoryEntry& e, std::uint64_t id) { return e.correction.id < id; });
    const auto index = static_cast<std::size_t>(at - history_.begin());
    history_.insert(at, HistoryEntry{correction, false, false, 0});
    if (correction.live) mark_redone(correction);
    if (focus_ != Focus::kHistory) {
      history_cursor_ = history_.size() - 1;
    } else if (index <= history_cursor_ && history_.size() > 1) {
      ++history_cursor_;  // the cursor stays on the entry it was on
    }
    return;
  }
  if (entry->correction.live && !correction.live) {
    log("correction " + std::to_string(correction.id) + " retracted", 0);
  }
  entry->correction = correction;
  if (!correction.live) entry->undo_pending = false;
}

// A new live correction of this teacher with the state and choice of a retracted one is
// that one given again (a redo, also one from before a restart): r there does nothing.
void StationModel::mark_redone(const CorrectionView& correction) {
  for (auto& entry : history_) {
    const CorrectionView& old = entry.correction;
    if (old.id < correction.id && !old.live && entry.redone_as == 0 &&
        old.point == correction.point && old.choice == correction.choice &&
        same_state(old.state, correction.state)) {
      entry.redone_as = correction.id;
      return;
    }
  }
}

void StationModel::answer_seen(const FeedbackView& feedback, std::uint64_t now_ns) {
  const bool queued = remove_request(feedback.robot_id, feedback.request_id);
  const bool known = done_.count({feedback.robot_id, feedback.request_id}) != 0;
  remember(feedback.robot_id, feedback.request_id);
  if (!queued || known) return;
  ++stats_.answered_elsewhere;
  const core::DecisionPoint point = feedback.revised.slot >= 0
                                        ? core::DecisionPoint::kDribbleDirection
                                        : core::DecisionPoint::kAction;
  const std::string what =
      feedback.revise ? "revised to " + core::describe(point, feedback.revised) : "approved";
  log(request_name(feedback.robot_id, feedback.request_id) + ": " + what + " at another station (" +
          (feedback.teacher.empty() ? "unknown" : feedback.teacher) + ")",
      now_ns);
}

void StationModel::undo_finished(std::uint64_t correction_id, bool ok, const std::string& detail,
                                 std::uint64_t now_ns) {
  HistoryEntry* entry = history_entry(correction_id);
  if (ok) {
    log("correction " + std::to_string(correction_id) + " retracted " + detail, now_ns);
    if (entry != nullptr) entry->correction.live = false;
  } else {
    log("retract of correction " + std::to_string(correction_id) + " failed: " + detail, now_ns,
        true);
  }
  if (entry != nullptr) entry->undo_pending = false;
}

void StationModel::redo_finished(std::uint64_t old_id, bool ok, std::uint64_t new_id,
                                 const std::string& detail, std::uint64_t now_ns) {
  HistoryEntry* entry = history_entry(old_id);
  if (entry != nullptr) entry->redo_pending = false;
  if (ok) {
    if (entry != nullptr) entry->redone_as = new_id;
    log("redo: correction " + std::to_string(old_id) + " stored again as " +
            std::to_string(new_id) + " " + detail,
        now_ns);
  } else {
    log("redo of correction " + std::to_string(old_id) + " failed: " + detail, now_ns, true);
  }
}

void StationModel::log(std::string text, std::uint64_t now_ns, bool warning) {
  log_.push_back(LogLine{now_ns, warning, std::move(text)});
  if (log_sink_) log_sink_(log_.back());
  while (log_.size() > log_capacity_) log_.pop_front();
  // Scrolled back, the pane keeps showing the lines the teacher is reading.
  if (log_scroll_ > 0) log_scroll_ = std::min(log_scroll_ + 1, log_.size() - 1);
}

std::vector<std::string> StationModel::store_operations() const {
  std::vector<std::string> out;
  for (const auto& entry : history_) {
    const std::string id = "#" + std::to_string(entry.correction.id);
    if (entry.undo_pending) out.push_back("retract of " + id);
    if (entry.redo_pending) out.push_back("redo of " + id);
  }
  return out;
}

const RequestView* StationModel::selected() const {
  return selected_ < queue_.size() ? &queue_[selected_] : nullptr;
}

const CorrectionView* StationModel::correction(std::uint64_t id) const {
  const auto it = corrections_.find(id);
  return it == corrections_.end() ? nullptr : &it->second;
}

void StationModel::select(std::size_t index) {
  selected_ = queue_.empty() ? 0 : std::min(index, queue_.size() - 1);
  reset_cursor();
}

void StationModel::reset_cursor() {
  const RequestView* request = selected();
  if (request == nullptr || request->point != core::DecisionPoint::kDribbleDirection) {
    slot_cursor_ = -1;
    return;
  }
  slot_cursor_ = request->proposal.slot;
  if (!request->offers(slot_cursor_) && !request->offered_slots.empty()) {
    slot_cursor_ = request->offered_slots.front();
  }
}

bool StationModel::remove_request(std::uint32_t robot_id, std::uint64_t request_id) {
  for (std::size_t i = 0; i < queue_.size(); ++i) {
    if (queue_[i].robot_id == robot_id && queue_[i].request_id == request_id) {
      const bool was_selected = i == selected_;
      queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
      if (was_selected) {
        select(0);  // back to the oldest request
      } else if (i < selected_) {
        --selected_;
      }
      return true;
    }
  }
  return false;
}

std::optional<Command> StationModel::take_answer(Answer answer, std::uint64_t now_ns) {
  const RequestView* request = selected();
  const core::DecisionPoint point = request->point;
  answer.incarnation = request->incarnation;
  log(request_name(answer.robot_id, answer.request_id) + " " + std::string(core::to_string(point)) +
          ": " + describe(answer, point),
      now_ns);
  note_answer(answer, *request);
  remove_request(answer.robot_id, answer.request_id);
  remember(answer.robot_id, answer.request_id);
  sent_[{answer.robot_id, answer.request_id}] = {answer, now_ns};
  ++(answer.revise ? stats_.revised : stats_.approved);
  return Command{answer};
}

std::vector<CorrectionView> StationModel::my_live_corrections() const {
  std::vector<CorrectionView> out;
  for (const auto& entry : history_) {
    if (entry.correction.live) out.push_back(entry.correction);
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.revision < b.revision; });
  return out;
}

std::optional<CorrectionView> StationModel::undo_target() const {
  const auto live = my_live_corrections();
  for (auto it = live.rbegin(); it != live.rend(); ++it) {
    bool pending = false;
    for (const auto& entry : history_) {
      if (entry.correction.id == it->id) pending = entry.undo_pending;
    }
    if (!pending) return *it;
  }
  return std::nullopt;
}

std::optional<Command> StationModel::retract(HistoryEntry& entry, std::uint64_t now_ns) {
  if (!entry.correction.live || entry.undo_pending) {
    log("correction " + std::to_string(entry.correction.id) +
            (entry.undo_pending ? " is being retracted" : " is retracted already (r redoes it)"),
        now_ns, true);
    return std::nullopt;
  }
  entry.undo_pending = true;
  log("retracting correction " + std::to_string(entry.correction.id) + " (" +
          core::describe(entry.correction.point, entry.correction.choice) + ")",
      now_ns);
  return Command{UndoCommand{entry.correction.id}};
}

std::optional<Command> StationModel::redo(HistoryEntry& entry, std::uint64_t now_ns) {
  const std::string name = "correction " + std::to_string(entry.correction.id);
  if (entry.redone_as != 0) {
    log(name + " was redone as #" + std::to_string(entry.redone_as) + " already: nothing to do",
        now_ns, true);
    return std::nullopt;
  }
  if (entry.redo_pending || entry.correction.live) {
    log(name + (entry.redo_pending ? " is being redone"
                                   : " is live: only a retracted one can be redone"),
        now_ns, true);
    return std::nullopt;
  }
  entry.redo_pending = true;
  log("redo: storing " + name + " again (" +
          core::describe(entry.correction.point, entry.correction.choice) + ")",
      now_ns);
  return Command{RedoCommand{entry.correction}};
}

std::optional<Command> StationModel::undo_key(std::uint64_t now_ns) {
  const auto target = undo_target();
  if (!target) {
    log("undo: no live correction of teacher " + teacher_id_ + " to retract", now_ns, true);
    return std::nullopt;
  }
  for (std::size_t i = 0; i < history_.size(); ++i) {
    if (history_[i].correction.id == target->id) history_cursor_ = i;
  }
  return retract(*history_entry(target->id), now_ns);
}

std::optional<Command> StationModel::history_key(Key key, std::uint64_t now_ns) {
  if (history_.empty()) {
    log("no correction of teacher " + teacher_id_ + " yet", now_ns, true);
    return std::nullopt;
  }
  history_cursor_ = std::min(history_cursor_, history_.size() - 1);
  HistoryEntry& entry = history_[history_cursor_];
  switch (key) {
    case Key::kNextRequest:
      history_cursor_ = std::min(history_cursor_ + 1, history_.size() - 1);
      return std::nullopt;
    case Key::kPrevRequest:
      if (history_cursor_ > 0) --history_cursor_;
      return std::nullopt;
    case Key::kRetract:
      return retract(entry, now_ns);
    case Key::kRedo:
      return redo(entry, now_ns);
    default:
      log("history keys: up/down browse, x retract, r redo, h or Esc back", now_ns, true);
      return std::nullopt;
  }
}

std::optional<Command> StationModel::quit_key(Key key, std::uint64_t now_ns) {
  if (quit_asked_) {
    quit_asked_ = false;
    if (key == Key::kQuit || key == Key::kYes) return Command{QuitCommand{}};
    log("quit cancelled", now_ns);
    return std::nullopt;
  }
  if (key != Key::kQuit) return std::nullopt;
  if (queue_.empty()) return Command{QuitCommand{}};
  quit_asked_ = true;
  return std::nullopt;
}

std::vector<Command> StationModel::handle_input(const std::vector<KeyPress>& keys, bool together,
                                                std::uint64_t now_ns) {
  std::vector<Command> out;
  // Nothing acts on what is not on screen, nor once the teacher quit.
  if (keys.empty() || !screen_complete_ || quitting()) return out;
  if (together) {
    if (held_.empty()) {
      log(std::to_string(keys.size()) +
              " key(s) came at once (a paste?): held, y does them, any other key drops them",
          now_ns, true);
    }
    for (const auto& key : keys) {
      if (held_.size() < kMaxHeldKeys) {
        held_.push_back(key);
      } else {
        ++held_dropped_;
      }
    }
    return out;
  }
  if (!held_.empty()) return release_held(keys.front().key, now_ns);
  for (const auto& key : keys) {
    auto command = handle_key(key.key, now_ns);
    if (!command) continue;
    out.push_back(*command);
    if (std::holds_alternative<QuitCommand>(*command)) break;
  }
  return out;
}

std::vector<Command> StationModel::release_held(Key decision, std::uint64_t now_ns) {
  const std::vector<KeyPress> held = std::exchange(held_, {});
  const std::size_t count = held.size() + std::exchange(held_dropped_, 0);
  const std::string what =
      std::to_string(count) + " key(s) that came at once: " + key_labels(held, 40);
  std::vector<Command> out;
  if (decision != Key::kYes) {
    log("dropped the " + what, now_ns);
    return out;
  }
  log("doing the " + what, now_ns);
  for (const auto& key : held) {
    auto command = handle_key(key.key, now_ns);
    if (!command) continue;
    out.push_back(*command);
    if (std::holds_alternative<QuitCommand>(*command)) break;  // the rest is not done
  }
  return out;
}

std::optional<Command> StationModel::handle_key(Key key, std::uint64_t now_ns) {
  // Nothing acts on what is not on screen (below 80x24 every key does nothing but
  // Ctrl-C, a signal), nor once the teacher quit.
  if (!screen_complete_ || quitting()) return std::nullopt;
  if (quit_asked_ || key == Key::kQuit) return quit_key(key, now_ns);
  if (help_open_) {
    help_open_ = false;  // any key closes the overlay, and does nothing else
    return std::nullopt;
  }
  switch (key) {
    case Key::kOther:
      return std::nullopt;
    case Key::kLogOlder:
      if (!log_.empty()) log_scroll_ = std::min(log_scroll_ + kLogScrollStep, log_.size() - 1);
      return std::nullopt;
    case Key::kLogNewer:
      log_scroll_ -= std::min(log_scroll_, kLogScrollStep);
      return std::nullopt;
    case Key::kHelp:
      help_open_ = true;
      return std::nullopt;
    case Key::kHistory:
      focus_ = focus_ == Focus::kHistory ? Focus::kQueue : Focus::kHistory;
      history_shown_ = focus_ == Focus::kHistory;
      return std::nullopt;
    case Key::kCancel:
      focus_ = Focus::kQueue;
      history_shown_ = false;
      return std::nullopt;
    case Key::kUndo:
      return undo_key(now_ns);
    case Key::kYes:
      return std::nullopt;
    default:
      break;
  }
  if (focus_ == Focus::kHistory) return history_key(key, now_ns);
  switch (key) {
    case Key::kNextRequest:
      if (!queue_.empty()) select((selected_ + 1) % queue_.size());
      return std::nullopt;
    case Key::kPrevRequest:
      if (!queue_.empty()) select((selected_ + queue_.size() - 1) % queue_.size());
      return std::nullopt;
    case Key::kRetract:
    case Key::kRedo:
      log("x and r act on the history: press h to open it", now_ns, true);
      return std::nullopt;
    default:
      break;
  }
  const RequestView* request = selected();
  if (request == nullptr) {
    log("no pending request", now_ns, true);
    return std::nullopt;
  }
  return answer_key(key, *request, now_ns);
}

std::optional<Command> StationModel::answer_key(Key key, const RequestView& request,
                                                std::uint64_t now_ns) {
  Answer answer{request.robot_id, request.request_id, request.incarnation, false, {}};
  const bool action_point = request.point == core::DecisionPoint::kAction;
  const auto robot = robots_.find(request.robot_id);
  if (robot != robots_.end() && (!robot->second.alive || finished(robot->second))) {
    log(request_name(request.robot_id, request.request_id) + ": the robot is gone; not answered",
        now_ns, true);
    return std::nullopt;
  }
  switch (key) {
    case Key::kApprove:
      return take_answer(answer, now_ns);
    case Key::kReviseShoot:
    case Key::kReviseDribble: {
      if (!action_point) {
        log("this is a dribble-direction request: pick a slot with the arrows and Enter", now_ns,
            true);
        return std::nullopt;
      }
      const auto action = key == Key::kReviseShoot ? core::Action::kShoot : core::Action::kDribble;
      if (action == request.proposal.action) {
        log(core::describe(request.point, request.proposal) +
                " is the robot's proposal: approved (nothing stored)",
            now_ns);
        return take_answer(answer, now_ns);
      }
      answer.revise = true;
      answer.revised.action = action;
      answer.revised.slot = -1;
      return take_answer(answer, now_ns);
    }
    case Key::kSlotLeft:
    case Key::kSlotRight: {
      if (action_point || request.offered_slots.empty()) return std::nullopt;
      // Slot 0 is the rightmost, so "left" walks up the slot numbers.
      const int step = key == Key::kSlotLeft ? 1 : -1;
      for (int slot = slot_cursor_ + step; slot >= 0 && slot < slot_count_; slot += step) {
        if (request.offers(slot)) {
          slot_cursor_ = slot;
          break;
        }
      }
      return std::nullopt;
    }
    case Key::kReviseSlot:
      if (action_point) {
        log("this is an action request: press s (shoot) or d (dribble)", now_ns, true);
        return std::nullopt;
      }
      if (!request.offers(slot_cursor_)) return std::nullopt;
      if (slot_cursor_ == request.proposal.slot) {
        log("slot " + std::to_string(slot_cursor_) +
                " is the robot's proposal: approved (nothing stored)",
            now_ns);
        return take_answer(answer, now_ns);
      }
      answer.revise = true;
      answer.revised.action = core::Action::kDribble;
      answer.revised.slot = slot_cursor_;
      return take_answer(answer, now_ns);
    default:
      return std::nullopt;
  }
}

}  // namespace cdemo::station
