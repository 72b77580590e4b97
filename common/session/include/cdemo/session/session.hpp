#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"

// A teaching session as a file of its own (JSON Lines, docs/formats.md "Session file"):
// every request a teacher saw, every answer it gave and how long it took, every trial's
// outcome and the world truths. Plain data and files: no DDS here.
namespace cdemo::session {

inline constexpr const char* kSessionFormat = "cdemo-session";
inline constexpr int kSessionVersion = 1;

struct Request {
  std::uint32_t robot = 0;
  std::uint64_t request_id = 0;
  std::uint32_t trial = 0;
  double sim_time_s = 0.0;
  double session_time_s = 0.0;
  core::DecisionPoint point = core::DecisionPoint::kAction;
  core::ObservedState state;
  core::Choice proposal;
  std::string reason;
  std::optional<core::Match> match;  // the robot's best stored correction, as it reported it
  double tau = 0.0;
  bool would_reuse = false;
  std::string mode;
  std::vector<int> offered_slots;
  std::uint64_t received_ns = 0;  // wall clock
};

struct Answer {
  std::uint32_t robot = 0;
  std::uint64_t request_id = 0;
  core::DecisionPoint point = core::DecisionPoint::kAction;
  bool revise = false;
  core::Choice choice;  // what the robot was told to do (the proposal when approved)
  std::string teacher;
  std::uint64_t answered_ns = 0;  // wall clock
  double taken_s = 0.0;           // from the request's arrival to the answer
  std::string why;                // the teacher's explanation, "" for a person
};

struct Truth {
  std::uint32_t robot = 0;
  std::uint64_t request_id = 0;
  std::string scenario;
  double attacker_x = 0.0, attacker_y = 0.0, attacker_heading = 0.0;
  double ball_x = 0.0, ball_y = 0.0;
  std::vector<double> defender_x, defender_y;
  double elapsed_s = 0.0;
  double time_limit_s = 0.0;
  std::uint64_t seed = 0;
};

struct Trial {
  std::uint32_t robot = 0;
  std::uint32_t trial = 0;
  std::string scenario;
  std::string outcome;
  double time_s = 0.0;
  std::uint32_t fouls = 0;
};

// Appends records to a session file, one JSON line each, flushed as written (a session
// cut short by a crash keeps what was answered). Thread-safe.
class Writer {
 public:
  // Creates (truncates) `path` and writes the header line. Errors name the path.
  [[nodiscard]] static Result<std::unique_ptr<Writer>> open(const std::string& path,
                                                            const std::string& teacher,
                                                            const std::string& program,
                                                            const core::DecisionConfig& config);
  void request(const Request& r);
  void answer(const Answer& a);
  void truth(const Truth& t);
  void trial(const Trial& t);
  // The closing line with the counts; later records are still accepted.
  void close();
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] bool failed() const;

 private:
  Writer(std::string path, std::ofstream out) : path_(std::move(path)), out_(std::move(out)) {}
  void line(const nlohmann::json& record);
  std::string path_;
  mutable std::mutex mutex_;
  std::ofstream out_;
  std::uint64_t requests_ = 0, answers_ = 0, revisions_ = 0, truths_ = 0, trials_ = 0;
};

struct Session {
  nlohmann::json header;
  std::vector<Request> requests;  // file order
  std::vector<Answer> answers;    // file order: the order the teacher gave them
  std::vector<Truth> truths;
  std::vector<Trial> trials;
  // The request an answer answers, or null.
  [[nodiscard]] const Request* request_of(const Answer& answer) const;
};

// Reads and validates a session file (bounded, each line like a JSON Lines line).
// Errors name the file, the line and the field.
[[nodiscard]] Result<Session> read(const std::string& path, const core::DecisionConfig& config);

// The corrections the session taught, as a store would have numbered them: one per
// revision, in answer order, ids from 1, the robot's observed state.
[[nodiscard]] std::vector<core::Correction> corrections_taught(const Session& session);

// The approvals the session gave (beyond the paper: approvals as evidence), in the same
// form: the approved choice at the robot's observed state, in answer order, ids from 1.
[[nodiscard]] std::vector<core::Correction> approvals_given(const Session& session);

// Both, as the store keeps them (docs/store.md, "Approvals"): every answer in answer
// order, a revision as a correction and an approval as an approval (kind), ids from 1
// shared by both kinds, as the reproducible demonstration's store numbers them.
[[nodiscard]] std::vector<core::Correction> answers_as_stored(const Session& session);

nlohmann::json request_to_json(const Request& r);
nlohmann::json answer_to_json(const Answer& a);

}  // namespace cdemo::session
