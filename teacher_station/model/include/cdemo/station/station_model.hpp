#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "cdemo/core/similarity.hpp"
#include "cdemo/station/views.hpp"

namespace cdemo::station {

// Keys the station understands, independent of the terminal library.
enum class Key {
  kApprove,        // a
  kReviseShoot,    // s
  kReviseDribble,  // d
  kSlotLeft,       // left arrow: towards higher slot numbers (the robot's left)
  kSlotRight,      // right arrow
  kReviseSlot,     // Enter: revise to the slot under the cursor (history: show the entry)
  kNextRequest,    // down arrow / Tab / j (history: the next entry)
  kPrevRequest,    // up arrow / Shift-Tab / k (history: the previous entry)
  kUndo,           // u: retract the newest live correction of this teacher
  kHistory,        // h: the history pane gets (or gives back) the keys
  kRetract,        // x: retract the history entry under the cursor
  kRedo,           // r: store a retracted history entry again
  kHelp,           // ?: the help overlay
  kYes,            // y: confirms a question
  kCancel,         // Esc: closes the overlay / the question / the history
  kQuit,           // q
  kLogOlder,       // PgUp: the log pane shows older lines
  kLogNewer,       // PgDn: newer lines
  kOther,          // any other key: does nothing, but closes an overlay or a question
};

// A key as it came from the terminal, with what the teacher would call it ("u",
// "Enter"), for showing keys that were held.
struct KeyPress {
  Key key = Key::kOther;
  std::string label;
};

struct UndoCommand {
  std::uint64_t correction_id = 0;
};
struct RedoCommand {
  CorrectionView correction;
};
struct QuitCommand {};
using Command = std::variant<Answer, UndoCommand, RedoCommand, QuitCommand>;

struct LogLine {
  std::uint64_t time_ns = 0;
  bool warning = false;
  std::string text;
};

// What this station's teacher did in the session, and what came of it.
struct SessionStats {
  std::uint64_t approved = 0;
  std::uint64_t revised = 0;
  std::uint64_t expired = 0;             // deadlines that passed while queued here
  std::uint64_t answered_elsewhere = 0;  // by another station
  std::uint64_t dropped = 0;             // the robot left before an answer
};

// A correction of this teacher, as the history pane lists it.
struct HistoryEntry {
  CorrectionView correction;
  bool undo_pending = false;
  bool redo_pending = false;
  std::uint64_t redone_as = 0;  // the correction a redo stored (0: not redone)
};

enum class Focus { kQueue, kHistory };

// What came of this station's latest answer to a robot, as far as the station can tell
// from what the robot does next: a foul (its status counts one more in the same trial),
// the trial's end (its outcome), its next request, or (ask mode) a decision it took
// alone after it: what follows that is the robot's, not the answer's.
struct AnswerResult {
  std::uint64_t request_id = 0;
  core::DecisionPoint point = core::DecisionPoint::kAction;
  core::Choice choice;  // what the robot was told to do
  bool revised = false;
  std::uint32_t trial = 0;
  std::uint32_t fouls_at_answer = 0;
  bool applied = false;      // the robot's status showed the answer as its last decision
  bool final = false;        // a foul or the trial's end; "then R9 #18" may still become one
  std::string result;        // "" while nothing is known: "goal in 1:23", "foul, ball replaced"
  std::string short_result;  // for the robot row: "goal", "foul", "then #18"
};

// A correction of this teacher that the state of a request matches above its tau: the
// teacher answered this situation before.
struct Repeat {
  std::uint64_t correction_id = 0;
  core::Choice choice;
  double similarity = 0.0;
};

// The state behind the station's screen: robots and their trials, the queue of
// pending requests (oldest first), the selection and slot cursor, the store, this
// teacher's corrections (history), the session's statistics and a log. Plain C++,
// single-threaded: the UI thread owns it and feeds it the DDS events.
class StationModel {
 public:
  // Throws std::invalid_argument for an empty teacher id or slot_count < 1.
  StationModel(std::string teacher_id, int slot_count, std::size_t log_capacity = 200);

  // Every log line is also handed to `sink` (e.g. the log file), as it is logged.
  void set_log_sink(std::function<void(const LogLine&)> sink) { log_sink_ = std::move(sink); }

  void update_robot(const RobotView& robot);
  void set_robot_alive(std::uint32_t robot_id, bool alive);
  void add_trial(const TrialView& trial, std::uint64_t now_ns);
  // Adds a request. A repeat of one queued, answered or expired here is ignored (robots
  // publish a pending request again until it is answered). Returns false if refused:
  // its deadline has passed already, or its robot is gone.
  bool add_request(const RequestView& request, std::uint64_t now_ns);
  // Drops the requests whose deadline has passed; logs each.
  std::size_t expire(std::uint64_t now_ns);
  void update_store(const StoreView& store);
  void update_correction(const CorrectionView& correction);
  // An answer written by another station: its request leaves this queue.
  void answer_seen(const FeedbackView& feedback, std::uint64_t now_ns);
  void log(std::string text, std::uint64_t now_ns, bool warning = false);
  // The store answered an undo/retract; a failed one makes that correction a target again.
  void undo_finished(std::uint64_t correction_id, bool ok, const std::string& detail,
                     std::uint64_t now_ns);
  void redo_finished(std::uint64_t old_id, bool ok, std::uint64_t new_id, const std::string& detail,
                     std::uint64_t now_ns);
  // The similarity that "answered here before" is measured with (default: a default
  // DecisionConfig of this slot count).
  void set_decision_config(const core::DecisionConfig& config);
  // Whether the screen can show everything (at least 80x24); below, keys do nothing.
  void set_screen_complete(bool complete) { screen_complete_ = complete; }

  // Turns a key into what the station must do, updating the selection. An answer
  // taken from the queue is removed from it.
  [[nodiscard]] std::optional<Command> handle_key(Key key, std::uint64_t now_ns);
  // Keys as they came from the terminal. `together`: they came at once (several in one
  // read, a bracketed paste, or right after such keys): a paste or keys typed ahead,
  // which are held and shown, not done. The next key alone decides: y does the held keys
  // in order (a quit among them ends them), any other key drops them. Below 80x24 and
  // while quitting no key does anything.
  [[nodiscard]] std::vector<Command> handle_input(const std::vector<KeyPress>& keys, bool together,
                                                  std::uint64_t now_ns);
  // Keys that came together and wait for y (or any other key, which drops them).
  [[nodiscard]] const std::vector<KeyPress>& held_keys() const { return held_; }
  [[nodiscard]] std::size_t held_dropped() const { return held_dropped_; }
  // The store operations this station started and has no answer for yet, as the teacher
  // is told of them ("retract of #2", "redo of #1").
  [[nodiscard]] std::vector<std::string> store_operations() const;
  // The teacher quit; the screen waits (at most until deadline_ns) for the store
  // operations above, and no key acts any more.
  void set_quitting(std::uint64_t deadline_ns) { quitting_deadline_ns_ = deadline_ns; }
  [[nodiscard]] bool quitting() const { return quitting_deadline_ns_ != 0; }
  [[nodiscard]] std::uint64_t quitting_deadline_ns() const { return quitting_deadline_ns_; }
  // How many lines the log pane is scrolled back from the newest (PgUp / PgDn).
  [[nodiscard]] std::size_t log_scroll() const { return log_scroll_; }
  // Removes a request answered by other means (e.g. a policy).
  bool remove_request(std::uint32_t robot_id, std::uint64_t request_id);
  // Answers to send again: a robot still republishing a request this station answered
  // did not get the answer (lost while the endpoints matched); taken once.
  [[nodiscard]] std::vector<Answer> take_resends();

  [[nodiscard]] const std::string& teacher_id() const { return teacher_id_; }
  // This station's latest answer to the robot and what came of it; null before one.
  [[nodiscard]] const AnswerResult* last_answer(std::uint32_t robot_id) const;
  // This teacher's live correction at the request's point most similar to its state, if
  // that similarity is above the request's tau.
  [[nodiscard]] std::optional<Repeat> answered_before(const RequestView& request) const;
  [[nodiscard]] int slot_count() const { return slot_count_; }
  [[nodiscard]] const std::map<std::uint32_t, RobotView>& robots() const { return robots_; }
  [[nodiscard]] const std::vector<TrialView>& trials(std::uint32_t robot_id) const;
  [[nodiscard]] const std::vector<RequestView>& queue() const { return queue_; }
  [[nodiscard]] const RequestView* selected() const;
  [[nodiscard]] std::size_t selected_index() const { return selected_; }
  // Slot under the cursor on the selected request's fan, -1 if it has none.
  [[nodiscard]] int slot_cursor() const { return slot_cursor_; }
  [[nodiscard]] const StoreView& store() const { return store_; }
  [[nodiscard]] const std::deque<LogLine>& log_lines() const { return log_; }
  // Any correction the station has seen, by id (for the match beside the state).
  [[nodiscard]] const CorrectionView* correction(std::uint64_t id) const;
  // This teacher's live corrections, newest revision last.
  [[nodiscard]] std::vector<CorrectionView> my_live_corrections() const;
  [[nodiscard]] std::optional<CorrectionView> undo_target() const;
  // This teacher's corrections, live and retracted, oldest first.
  [[nodiscard]] const std::vector<HistoryEntry>& history() const { return history_; }
  [[nodiscard]] std::size_t history_cursor() const { return history_cursor_; }
  [[nodiscard]] bool history_shown() const { return history_shown_; }
  [[nodiscard]] Focus focus() const { return focus_; }
  [[nodiscard]] bool help_open() const { return help_open_; }
  [[nodiscard]] bool quit_asked() const { return quit_asked_; }
  [[nodiscard]] const SessionStats& stats() const { return stats_; }
  [[nodiscard]] std::uint64_t answers_sent() const { return stats_.approved + stats_.revised; }
  // Whether a robot finished its trials (said so, or a trial result came and it left).
  [[nodiscard]] static bool finished(const RobotView& robot) {
    return robot.fsm_state == "trials_done";
  }

 private:
  using RequestKey = std::pair<std::uint32_t, std::uint64_t>;
  void select(std::size_t index);
  void reset_cursor();
  void remember(std::uint32_t robot_id, std::uint64_t request_id);
  void drop_requests_of(std::uint32_t robot_id, const std::string& why, std::uint64_t now_ns);
  HistoryEntry* history_entry(std::uint64_t id);
  std::optional<Command> take_answer(Answer answer, std::uint64_t now_ns);
  std::optional<Command> answer_key(Key key, const RequestView& request, std::uint64_t now_ns);
  std::optional<Command> history_key(Key key, std::uint64_t now_ns);
  std::optional<Command> quit_key(Key key, std::uint64_t now_ns);
  std::optional<Command> undo_key(std::uint64_t now_ns);
  std::optional<Command> retract(HistoryEntry& entry, std::uint64_t now_ns);
  std::optional<Command> redo(HistoryEntry& entry, std::uint64_t now_ns);
  void mark_redone(const CorrectionView& correction);
  void note_answer(const Answer& answer, const RequestView& request);
  void set_result(std::uint32_t robot_id, std::string result, std::string short_result, bool final,
                  std::uint64_t now_ns);
  void result_from_status(const RobotView& robot);
  std::vector<Command> release_held(Key decision, std::uint64_t now_ns);

  std::string teacher_id_;
  int slot_count_;
  std::size_t log_capacity_;
  std::function<void(const LogLine&)> log_sink_;
  std::map<std::uint32_t, RobotView> robots_;
  std::map<std::uint32_t, std::vector<TrialView>> trials_;
  std::vector<RequestView> queue_;
  std::size_t selected_ = 0;
  int slot_cursor_ = -1;
  StoreView store_;
  std::map<std::uint64_t, CorrectionView> corrections_;
  std::vector<HistoryEntry> history_;
  std::size_t history_cursor_ = 0;
  bool history_shown_ = false;  // the history pane replaces the request at 80x24
  Focus focus_ = Focus::kQueue;
  bool help_open_ = false;
  bool quit_asked_ = false;
  bool screen_complete_ = true;
  std::set<RequestKey> done_;          // answered, expired or dropped here
  std::deque<RequestKey> done_order_;  // oldest first, bounded
  std::map<RequestKey, std::pair<Answer, std::uint64_t>> sent_;  // answer, when (among done_)
  std::vector<Answer> resends_;
  std::deque<LogLine> log_;
  std::size_t log_scroll_ = 0;
  SessionStats stats_;
  std::vector<KeyPress> held_;
  std::size_t held_dropped_ = 0;  // keys beyond the held maximum
  std::uint64_t quitting_deadline_ns_ = 0;
  std::map<std::uint32_t, AnswerResult> answers_;
  core::StateSimilarity similarity_;
};

// "R11 #3": the robot and the counter part of the request id (the run nonce in the
// high bits adds nothing for a person). Used on the screen and in every log line.
[[nodiscard]] std::string request_name(std::uint32_t robot_id, std::uint64_t request_id);

}  // namespace cdemo::station
