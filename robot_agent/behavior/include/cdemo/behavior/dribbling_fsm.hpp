#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cdemo/behavior/ball_search.hpp"
#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/behavior/perception.hpp"
#include "cdemo/behavior/step_trace.hpp"
#include "cdemo/behavior/stuck_monitor.hpp"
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
  std::string why;                             // for the trace: why the next state
  core::Action action = core::Action::kShoot;  // kSelectAction
};

// The transition function, kept apart from the actions: pure, and tested edge by edge.
[[nodiscard]] FsmState next_state(FsmState current, const StepOutcome& outcome);

// How the behaviour finds and reaches the ball from its own ball estimate (paper Section
// III-C: pan the head; if the ball is not found, turn in place and look again; here an
// escalating search, ball_search.hpp).
struct BallSkillsConfig {
  BallSearchConfig search;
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
  // After this many line-ups since the last kick that sent the robot back, it lines up
  // on whatever it believes: the fine steps reach the ball from anywhere in front
  // (the approach's own error would otherwise repeat for ever).
  int line_up_retries = 3;
  // Where the robot's own kicks usually send the ball (its kick engine's nominal roll on
  // a clean carpet, as a team calibrates it): the search after a kick looks there first.
  double expected_shot_m = 4.0;
  double expected_dribble_m = 1.0;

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
  StuckMonitorConfig stuck;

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
  // Starts trial `trial` at a decision point, the robot lined up behind the ball: in
  // kSelectAction with `observed` as what its scan saw, or in kScanFreeSpace without.
  // A teacher's rollouts begin here (robot_agent/model).
  void resume_at_decision(std::uint32_t trial, const std::optional<core::ObservedState>& observed);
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
  // What the last step did (for --trace), and the trial's loop watch.
  [[nodiscard]] const StepTrace& last_step() const { return trace_; }
  [[nodiscard]] const StuckMonitor& stuck_monitor() const { return stuck_; }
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
  // Runs one sweep of the search; true when the ball was seen.
  bool sweep_for_ball(const SearchSweep& sweep, StepOutcome& outcome);
  // The body move of the search after a sweep that saw nothing.
  StepOutcome search_move(const SearchMove& move);
  // The ball belief is gone: remember where it was for the search.
  void forget_ball();
  // How far round the ball (radians) the approach comes after `fouls` fouled approaches.
  [[nodiscard]] static double approach_side(int fouls);
  void begin_trace();
  void end_trace(const StepOutcome& outcome, FsmState next);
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
  BallSearch search_;
  StuckMonitor stuck_;
  StepTrace trace_;
  double head_pan_ = 0.0;
  double head_tilt_ = 0.0;
  int approach_fouls_ = 0;  // approaches that fouled since the last kick
};

}  // namespace cdemo::behavior
