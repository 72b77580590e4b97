#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/behavior/perception.hpp"
#include "cdemo/hardware/robot_hardware.hpp"

namespace cdemo::behavior {

// The ball dribbling behaviour of Fig. 5 as named states.
enum class FsmState {
  kSearchBall,
  kApproachBall,
  kLineUp,
  kScanFreeSpace,
  kSelectAction,
  kSelectDribbleDirection,
  kKick,
  kFinished,
};
[[nodiscard]] std::string_view to_string(FsmState state);

// What a state's action reports. Transitions look at nothing else.
struct StepOutcome {
  bool trial_over = false;
  bool ball_lost = false;
  bool ball_far = false;                       // kLineUp: seen, but out of line-up reach
  bool ball_found = true;                      // kSearchBall
  core::Action action = core::Action::kShoot;  // kSelectAction
};

// The transition function, kept apart from the actions: pure, and tested edge by edge.
[[nodiscard]] FsmState next_state(FsmState current, const StepOutcome& outcome);

// How the behaviour finds and reaches the ball from its own ball estimate (paper Section
// III-C: pan the head; if the ball is not found, turn in place and look again).
struct BallSkillsConfig {
  // Head stops of one search, in order, each read with both cameras. With the 47.8 degree
  // view the pans cover +-110 degrees; at the tilt the bottom camera sees the ground from
  // the feet to 0.5 m and the top camera from 0.64 m on.
  std::vector<double> search_pans = {0.0, 0.75, 1.5, -0.75, -1.5};
  double search_tilt = 0.35;
  // Turn after a search that saw nothing: half a turn brings the unseen side into view.
  double search_turn = 3.14159265358979323846;
  // The approach ends this far behind the believed ball, facing it.
  double approach_distance_m = 0.20;
  // Nearer than this to the approach spot (and facing the ball within skip_turn_rad)
  // the robot does not walk.
  double skip_walk_m = 0.03;
  double skip_turn_rad = 0.1;
  // Before lining up the robot looks at the ball again (head tilt); a belief farther
  // than line_up_reach_m from the approach spot sends it back to approaching.
  double look_tilt = 0.35;
  double line_up_reach_m = 0.12;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct FsmConfig {
  std::uint32_t robot_id = 1;
  int slot_count = 15;  // N of the decision core
  // High bits of every request id, so that ids from two runs of one robot differ.
  std::uint64_t request_nonce = 0;
  // Low bits of the first request id; a runner that makes one FSM per trial carries
  // next_request() over so that ids stay unique within the process.
  std::uint32_t first_request = 1;
  // A safety bound on steps per trial; the referee's time limit ends trials first.
  int max_steps = 5000;
  BallSkillsConfig ball;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct DecisionRecord {
  std::uint64_t request_id = 0;
  double sim_time_s = 0.0;
  core::ObservedState state;  // what the robot saw
  core::Decision decision;
};

// Runs the behaviour on a robot. Inputs: the hardware, a decision maker, perception.
// Outputs: the decisions taken and the state/time-in-state for status displays.
class DribblingFsm {
 public:
  // Called after every step, e.g. to publish the robot's status.
  using StepObserver = std::function<void(const DribblingFsm&)>;

  DribblingFsm(hardware::RobotHardware hardware, DecisionMaker& decisions,
               FreeSpacePerception& perception, BallPerception& ball, FsmConfig config);

  // Starts trial `trial` in kSearchBall.
  void reset(std::uint32_t trial);
  // Runs the current state's action, then the transition; returns the new state.
  FsmState step();
  // Steps until kFinished (or max_steps).
  void run(const StepObserver& observer = {});

  [[nodiscard]] FsmState state() const { return state_; }
  [[nodiscard]] double time_in_state_s() const;
  [[nodiscard]] const std::vector<DecisionRecord>& decisions() const { return decisions_; }
  [[nodiscard]] std::uint32_t trial() const { return trial_; }
  // The pose estimate of the last free-space scan (what the robot believes).
  [[nodiscard]] const std::optional<geometry::Pose2>& pose_estimate() const {
    return pose_estimate_;
  }
  // The ball belief (robot frame) as the behaviour holds it now.
  [[nodiscard]] const std::optional<vision::BallEstimate>& ball_estimate() const {
    return ball_.estimate();
  }
  [[nodiscard]] int steps() const { return steps_; }
  [[nodiscard]] std::uint32_t next_request() const { return next_request_; }

 private:
  StepOutcome act(FsmState state);
  StepOutcome search_ball();
  StepOutcome approach_ball();
  StepOutcome line_up();
  StepOutcome scan_free_space();
  StepOutcome select_action();
  StepOutcome select_dribble_direction();
  StepOutcome kick();
  core::Decision decide(core::DecisionPoint point);
  // The outcome of a skill, after moving the ball belief by the skill's odometry (and
  // forgetting it when the skill lost the ball).
  StepOutcome track(const hardware::SkillResult& result);
  // Reads both cameras at the head's current angles into the ball belief; true when a
  // percept was fused.
  bool look_for_ball(double pan, double tilt);

  hardware::RobotHardware hw_;
  DecisionMaker& decisions_maker_;
  FreeSpacePerception& perception_;
  BallPerception& ball_;
  FsmConfig config_;
  core::SlotFan fan_;

  FsmState state_ = FsmState::kSearchBall;
  double state_entered_s_ = 0.0;
  std::uint32_t trial_ = 0;
  int steps_ = 0;
  std::uint32_t next_request_ = 1;
  std::optional<core::ObservedState> observation_;
  std::optional<geometry::Pose2> pose_estimate_;
  core::Action chosen_action_ = core::Action::kShoot;
  int chosen_slot_ = -1;
  std::vector<DecisionRecord> decisions_;
};

}  // namespace cdemo::behavior
