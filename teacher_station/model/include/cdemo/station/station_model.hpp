#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "cdemo/station/views.hpp"

namespace cdemo::station {

// Keys the station understands, independent of the terminal library.
enum class Key {
  kApprove,        // a
  kReviseShoot,    // s
  kReviseDribble,  // d
  kSlotLeft,       // left arrow: towards higher slot numbers (the robot's left)
  kSlotRight,      // right arrow
  kReviseSlot,     // Enter: revise to the slot under the cursor
  kNextRequest,    // down arrow / Tab
  kPrevRequest,    // up arrow
  kUndo,           // u
  kQuit,           // q
};

struct UndoCommand {
  std::uint64_t correction_id = 0;
};
struct QuitCommand {};
using Command = std::variant<Answer, UndoCommand, QuitCommand>;

struct LogLine {
  std::uint64_t time_ns = 0;
  bool warning = false;
  std::string text;
};

// The state behind the station's screen: robots, the queue of pending requests
// (oldest first), the selection and slot cursor, the store, this teacher's
// corrections and a log. Plain C++, single-threaded: the UI thread owns it and feeds
// it the DDS events.
class StationModel {
 public:
  // Throws std::invalid_argument for an empty teacher id or slot_count < 1.
  StationModel(std::string teacher_id, int slot_count, std::size_t log_capacity = 200);

  void update_robot(const RobotView& robot);
  void set_robot_alive(std::uint32_t robot_id, bool alive);
  // Adds a request (a repeat of one already queued is ignored). Returns false if
  // refused: its deadline has passed already.
  bool add_request(const RequestView& request, std::uint64_t now_ns);
  // Drops the requests whose deadline has passed; logs each.
  std::size_t expire(std::uint64_t now_ns);
  void update_store(const StoreView& store);
  void update_correction(const CorrectionView& correction);
  void log(std::string text, std::uint64_t now_ns, bool warning = false);
  // The store answered an undo; a failed one makes that correction a target again.
  void undo_finished(std::uint64_t correction_id, bool ok, const std::string& detail,
                     std::uint64_t now_ns);

  // Turns a key into what the station must do, updating the selection. An answer
  // taken from the queue is removed from it.
  [[nodiscard]] std::optional<Command> handle_key(Key key, std::uint64_t now_ns);
  // Removes a request answered by other means (e.g. a policy).
  bool remove_request(std::uint32_t robot_id, std::uint64_t request_id);

  [[nodiscard]] const std::string& teacher_id() const { return teacher_id_; }
  [[nodiscard]] int slot_count() const { return slot_count_; }
  [[nodiscard]] const std::map<std::uint32_t, RobotView>& robots() const { return robots_; }
  [[nodiscard]] const std::vector<RequestView>& queue() const { return queue_; }
  [[nodiscard]] const RequestView* selected() const;
  [[nodiscard]] std::size_t selected_index() const { return selected_; }
  // Slot under the cursor on the selected request's fan, -1 if it has none.
  [[nodiscard]] int slot_cursor() const { return slot_cursor_; }
  [[nodiscard]] const StoreView& store() const { return store_; }
  [[nodiscard]] const std::deque<LogLine>& log_lines() const { return log_; }
  // This teacher's live corrections, newest revision last.
  [[nodiscard]] std::vector<CorrectionView> my_live_corrections() const;
  [[nodiscard]] std::optional<CorrectionView> undo_target() const;
  [[nodiscard]] std::uint64_t answers_sent() const { return answers_sent_; }

 private:
  void select(std::size_t index);
  void reset_cursor();
  std::optional<Command> take_answer(Answer answer, std::uint64_t now_ns);

  std::string teacher_id_;
  int slot_count_;
  std::size_t log_capacity_;
  std::map<std::uint32_t, RobotView> robots_;
  std::vector<RequestView> queue_;
  std::size_t selected_ = 0;
  int slot_cursor_ = -1;
  StoreView store_;
  std::map<std::uint64_t, CorrectionView> mine_;
  std::set<std::uint64_t> undo_requested_;
  std::deque<LogLine> log_;
  std::uint64_t answers_sent_ = 0;
};

}  // namespace cdemo::station
