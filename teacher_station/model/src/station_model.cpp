#include "cdemo/station/station_model.hpp"

#include <algorithm>
#include <stdexcept>

namespace cdemo::station {

bool RequestView::offers(int slot) const {
  return std::find(offered_slots.begin(), offered_slots.end(), slot) != offered_slots.end();
}

std::string describe(const Answer& answer, core::DecisionPoint point) {
  if (!answer.revise) return "approve";
  return "revise to " + core::describe(point, answer.revised);
}

StationModel::StationModel(std::string teacher_id, int slot_count, std::size_t log_capacity)
    : teacher_id_(std::move(teacher_id)), slot_count_(slot_count), log_capacity_(log_capacity) {
  if (teacher_id_.empty()) throw std::invalid_argument("StationModel: teacher id is empty");
  if (slot_count_ < 1) throw std::invalid_argument("StationModel: slot_count must be >= 1");
  if (log_capacity_ == 0) throw std::invalid_argument("StationModel: log_capacity must be > 0");
}

void StationModel::update_robot(const RobotView& robot) {
  auto [it, inserted] = robots_.insert_or_assign(robot.robot_id, robot);
  (void)it;
  if (inserted) log("robot " + std::to_string(robot.robot_id) + " joined (" + robot.mode + ")", 0);
}

void StationModel::set_robot_alive(std::uint32_t robot_id, bool alive) {
  auto it = robots_.find(robot_id);
  if (it == robots_.end() || it->second.alive == alive) return;
  it->second.alive = alive;
  log("robot " + std::to_string(robot_id) + (alive ? " is back" : " lost (liveliness lapsed)"), 0,
      !alive);
}

bool StationModel::add_request(const RequestView& request, std::uint64_t now_ns) {
  for (const auto& queued : queue_) {
    if (queued.robot_id == request.robot_id && queued.request_id == request.request_id) {
      return true;
    }
  }
  if (request.deadline_ns <= now_ns) {
    log("request R" + std::to_string(request.robot_id) + " #" + std::to_string(request.request_id) +
            " arrived after its deadline",
        now_ns, true);
    return false;
  }
  queue_.push_back(request);
  if (queue_.size() == 1) select(0);
  return true;
}

std::size_t StationModel::expire(std::uint64_t now_ns) {
  const RequestView* before = selected();
  const std::uint64_t keep_robot = before != nullptr ? before->robot_id : 0;
  const std::uint64_t keep_request = before != nullptr ? before->request_id : 0;
  std::size_t dropped = 0;
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (it->deadline_ns <= now_ns) {
      log("R" + std::to_string(it->robot_id) + " #" + std::to_string(it->request_id) + " " +
              std::string(core::to_string(it->point)) + ": deadline passed, robot went on alone",
          now_ns, true);
      it = queue_.erase(it);
      ++dropped;
    } else {
      ++it;
    }
  }
  if (dropped > 0) {
    // Keep the teacher on the request they were looking at when it is still there.
    std::size_t index = 0;
    for (std::size_t i = 0; i < queue_.size(); ++i) {
      if (queue_[i].robot_id == keep_robot && queue_[i].request_id == keep_request) index = i;
    }
    const bool same = before != nullptr && index < queue_.size() &&
                      queue_[index].robot_id == keep_robot &&
                      queue_[index].request_id == keep_request;
    if (same) {
      selected_ = index;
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

void StationModel::update_correction(const CorrectionView& correction) {
  if (correction.live) {
    mine_[correction.id] = correction;
  } else if (mine_.erase(correction.id) > 0) {
    log("correction " + std::to_string(correction.id) + " retracted", 0);
  }
  if (!correction.live) undo_requested_.erase(correction.id);
}

void StationModel::undo_finished(std::uint64_t correction_id, bool ok, const std::string& detail,
                                 std::uint64_t now_ns) {
  if (ok) {
    log("undo: correction " + std::to_string(correction_id) + " retracted " + detail, now_ns);
    mine_.erase(correction_id);
  } else {
    log("undo of correction " + std::to_string(correction_id) + " failed: " + detail, now_ns, true);
  }
  undo_requested_.erase(correction_id);
}

void StationModel::log(std::string text, std::uint64_t now_ns, bool warning) {
  log_.push_back(LogLine{now_ns, warning, std::move(text)});
  while (log_.size() > log_capacity_) log_.pop_front();
}

const RequestView* StationModel::selected() const {
  return selected_ < queue_.size() ? &queue_[selected_] : nullptr;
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
        select(selected_);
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
  log("R" + std::to_string(answer.robot_id) + " #" + std::to_string(answer.request_id) + " " +
          std::string(core::to_string(point)) + ": " + describe(answer, point),
      now_ns);
  remove_request(answer.robot_id, answer.request_id);
  ++answers_sent_;
  return Command{answer};
}

std::vector<CorrectionView> StationModel::my_live_corrections() const {
  std::vector<CorrectionView> out;
  for (const auto& [id, correction] : mine_) out.push_back(correction);
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.revision < b.revision; });
  return out;
}

std::optional<CorrectionView> StationModel::undo_target() const {
  const auto live = my_live_corrections();
  for (auto it = live.rbegin(); it != live.rend(); ++it) {
    if (undo_requested_.count(it->id) == 0) return *it;
  }
  return std::nullopt;
}

std::optional<Command> StationModel::handle_key(Key key, std::uint64_t now_ns) {
  const RequestView* request = selected();
  switch (key) {
    case Key::kQuit:
      return Command{QuitCommand{}};
    case Key::kUndo: {
      auto target = undo_target();
      if (!target) {
        log("undo: no correction of teacher " + teacher_id_ + " to retract", now_ns, true);
        return std::nullopt;
      }
      undo_requested_.insert(target->id);
      log("undo: retracting correction " + std::to_string(target->id) + " (" +
              core::describe(target->point, target->choice) + ")",
          now_ns);
      return Command{UndoCommand{target->id}};
    }
    case Key::kNextRequest:
      if (!queue_.empty()) select((selected_ + 1) % queue_.size());
      return std::nullopt;
    case Key::kPrevRequest:
      if (!queue_.empty()) select((selected_ + queue_.size() - 1) % queue_.size());
      return std::nullopt;
    default:
      break;
  }
  if (request == nullptr) {
    log("no pending request", now_ns, true);
    return std::nullopt;
  }
  Answer answer{request->robot_id, request->request_id, request->incarnation, false, {}};
  const bool action_point = request->point == core::DecisionPoint::kAction;
  switch (key) {
    case Key::kApprove:
      return take_answer(answer, now_ns);
    case Key::kReviseShoot:
    case Key::kReviseDribble:
      if (!action_point) {
        log("this is a dribble-direction request: pick a slot with the arrows and Enter", now_ns,
            true);
        return std::nullopt;
      }
      answer.revise = true;
      answer.revised.action =
          key == Key::kReviseShoot ? core::Action::kShoot : core::Action::kDribble;
      answer.revised.slot = -1;
      return take_answer(answer, now_ns);
    case Key::kSlotLeft:
    case Key::kSlotRight: {
      if (action_point || request->offered_slots.empty()) return std::nullopt;
      // Slot 0 is the rightmost, so "left" walks up the slot numbers.
      const int step = key == Key::kSlotLeft ? 1 : -1;
      for (int slot = slot_cursor_ + step; slot >= 0 && slot < slot_count_; slot += step) {
        if (request->offers(slot)) {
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
      if (!request->offers(slot_cursor_)) return std::nullopt;
      answer.revise = true;
      answer.revised.action = core::Action::kDribble;
      answer.revised.slot = slot_cursor_;
      return take_answer(answer, now_ns);
    default:
      return std::nullopt;
  }
}

}  // namespace cdemo::station
