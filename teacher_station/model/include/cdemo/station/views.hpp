#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/types.hpp"

// What the teacher station knows, as plain data: the DDS adapter fills these from
// validated samples, the model and the policies read them.
namespace cdemo::station {

// A decision request from a robot, waiting for the teacher.
struct RequestView {
  std::uint32_t robot_id = 0;
  std::uint64_t request_id = 0;
  // The asking process's random identity (docs/topics.md, "Identities"); echoed in the
  // answer so a restarted robot that reuses request ids ignores answers meant for the old one.
  std::uint64_t incarnation = 0;
  core::DecisionPoint point = core::DecisionPoint::kAction;
  core::ObservedState state;
  core::Choice proposal;
  std::optional<core::Match> match;  // best stored correction, any similarity
  std::uint64_t deadline_ns = 0;     // system clock
  std::string mode;
  std::vector<int> offered_slots;  // kDribbleDirection only
  std::uint64_t received_ns = 0;   // system clock, when the station got it
  std::string reason;              // why the hand-coded selectors chose the proposal
  double tau = 0.0;                // the robot's reuse threshold
  bool would_reuse = false;        // the robot's reuse rule would replay the match
  std::uint32_t trial = 0;         // the robot's trial index
  double sim_time_s = 0.0;         // simulated time in the trial
  double session_time_s = 0.0;     // simulated time since the robot's first trial

  [[nodiscard]] bool offers(int slot) const;
};

struct RobotView {
  std::uint32_t robot_id = 0;
  std::string mode;
  std::string fsm_state;
  float pose_x = 0.0F;
  float pose_y = 0.0F;
  float pose_heading = 0.0F;
  bool ball_seen = false;
  float ball_x = 0.0F;
  float ball_y = 0.0F;
  std::string last_decision;
  std::string last_decider;
  std::uint64_t corrections_revision = 0;
  std::uint32_t live_corrections = 0;
  std::uint32_t trial = 0;
  std::uint32_t deadline_misses = 0;
  // The run's tallies as the robot counts them (a station started again has them too).
  std::uint32_t trials_ended = 0;
  std::uint32_t goals = 0;
  std::uint32_t fouls = 0;        // over the ended trials
  std::uint32_t trial_fouls = 0;  // in the trial running
  std::string last_outcome;       // of the last ended trial, "" before one ended
  double last_time_s = 0.0;
  bool alive = true;  // within its liveliness lease
};

struct StoreView {
  bool seen = false;       // a status sample arrived at some point
  bool reachable = false;  // and its writer is alive
  std::uint64_t revision = 0;
  std::uint32_t live_count = 0;
  std::string health = "unknown";
  // Where it stores (StoreStatus): "sqlite" or "etcd" ("" from an older store), the
  // file or the endpoints, whether the etcd quorum answers, the serving gateway.
  std::string engine;
  std::string location;
  bool quorum = true;
  std::string gateway;
};

// Ground truth of a simulated world at one decision (WorldTruth).
struct TruthView {
  std::uint32_t robot_id = 0;
  std::uint64_t request_id = 0;
  std::string scenario;
  double attacker_x = 0.0;
  double attacker_y = 0.0;
  double attacker_heading = 0.0;
  double ball_x = 0.0;
  double ball_y = 0.0;
  std::vector<double> defender_x;
  std::vector<double> defender_y;
  double elapsed_s = 0.0;
  double time_limit_s = 0.0;
  std::uint64_t seed = 0;
};

// A correction in the store (the newest version the station has seen).
struct CorrectionView {
  std::uint64_t id = 0;
  std::uint64_t revision = 0;
  core::DecisionPoint point = core::DecisionPoint::kAction;
  core::Choice choice;
  std::uint32_t author_robot = 0;
  bool live = true;
  std::string teacher;
  core::ObservedState state;  // for showing a match beside the current state, and redo
};

// One finished trial of a robot (TrialResult).
struct TrialView {
  std::uint32_t robot_id = 0;
  std::uint32_t trial = 0;
  std::string outcome;  // goal, out, own_goal, missed, timeout
  double time_s = 0.0;
  std::uint32_t fouls = 0;
  std::string scenario;
};

// An answer some station wrote (ours excluded), seen on the feedback topic.
struct FeedbackView {
  std::uint32_t robot_id = 0;
  std::uint64_t request_id = 0;
  bool revise = false;
  core::Choice revised;
  std::string teacher;
};

// The teacher's answer to one request.
struct Answer {
  std::uint32_t robot_id = 0;
  std::uint64_t request_id = 0;
  std::uint64_t incarnation = 0;  // the request's, echoed
  bool revise = false;
  core::Choice revised;  // when revise
};

[[nodiscard]] std::string describe(const Answer& answer, core::DecisionPoint point);

}  // namespace cdemo::station
