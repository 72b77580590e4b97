#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/behavior/dribbling_fsm.hpp"
#include "cdemo/sim/scenario.hpp"
#include "cdemo/sim/pose_estimator.hpp"
#include "cdemo/sim/sim_config.hpp"
#include "cdemo/sim/simulator.hpp"
#include "cdemo/vision/perception.hpp"

namespace cdemo::agent {

// One trial as Table I reports it, plus what it took.
struct TrialRecord {
  std::uint32_t trial = 0;
  std::uint64_t seed = 0;
  sim::Outcome outcome = sim::Outcome::kNone;
  double time_s = 0.0;  // simulated seconds until the trial ended
  int fouls = 0;
  int kicks = 0;
  int missed_contacts = 0;  // kicks whose foot did not meet the ball (estimate off)
  int decisions = 0;
  int corrections_used = 0;  // decisions answered by a stored correction
  int teacher_answers = 0;   // decisions answered by a teacher
  int deadline_fallbacks = 0;
  int frames = 0;             // camera images rendered and scanned
  double time_limit_s = 0.0;  // the limit this trial ran under
  // The trial's first decision: "shoot", "slot N" (a dribble) or "" (none taken).
  std::string first_choice;
  // A timeout's cause, from the FSM's stuck monitor: "stuck: no ball seen for 212 s",
  // "stuck: line-up repeated 14 times", "slow: 3 kicks, the last at 540 s"; "" otherwise.
  std::string stuck_cause;
  double wall_s = 0.0;
  std::vector<sim::TrajectorySegment> trajectory;
  std::vector<behavior::DecisionRecord> decision_log;
};

struct TrialSummary {
  int trials = 0;
  int goals = 0;
  double mean_s = 0.0;  // over goals only, as in Table I
  double std_s = 0.0;   // sample standard deviation over goals (0 for one goal)
  int stuck = 0;        // timeouts whose cause is "stuck: ..."
};
// A timeout whose cause is a loop ("stuck: ..."), not a slow but moving trial.
[[nodiscard]] bool is_stuck(const TrialRecord& record);
[[nodiscard]] TrialSummary summarize(const std::vector<TrialRecord>& records);

struct RunnerConfig {
  std::uint32_t robot_id = 1;
  core::DecisionConfig decision;
  sim::SimConfig sim;
  sim::PoseNoise pose_noise;
  std::uint64_t request_nonce = 0;  // see FsmConfig
};

// Runs trials of one scenario: a fresh simulated world per trial (seeded by
// sim::trial_seed), the robot seeing it through the rendered camera. Owns the
// renderer and perception so that they are built once per run.
class TrialRunner {
 public:
  // Called after every FSM step: (fsm, world truth) for status displays and hooks.
  using StepHook = std::function<void(const behavior::DribblingFsm&, const sim::WorldState&)>;
  // Asked between steps; true stops the trial early (it is recorded as it stands).
  using StopCheck = std::function<bool()>;

  TrialRunner(sim::Scenario scenario, RunnerConfig config, behavior::DecisionMaker& decisions);
  ~TrialRunner();
  TrialRunner(const TrialRunner&) = delete;
  TrialRunner& operator=(const TrialRunner&) = delete;

  // The world of the trial in progress (valid inside hooks and decide()).
  [[nodiscard]] const sim::WorldState* current_world() const;
  [[nodiscard]] std::uint64_t current_seed() const { return current_seed_; }
  [[nodiscard]] std::uint32_t current_trial() const { return current_trial_; }
  // Fouls the referee called in the trial in progress so far (0 between trials).
  [[nodiscard]] int current_fouls() const;
  [[nodiscard]] const sim::Scenario& scenario() const { return scenario_; }

  // `time_limit_s` > 0 ends the trial earlier than the scenario's limit (a session's
  // time budget running out); 0 uses the scenario's.
  [[nodiscard]] TrialRecord run_trial(std::uint32_t trial, const StepHook& on_step = {},
                                      const StopCheck& should_stop = {}, double time_limit_s = 0.0);
  // The limit of the trial in progress (or of the last one).
  [[nodiscard]] double current_time_limit_s() const { return current_time_limit_s_; }

 private:
  struct Impl;
  sim::Scenario scenario_;
  RunnerConfig config_;
  behavior::DecisionMaker& decisions_;
  std::uint64_t current_seed_ = 0;
  std::uint32_t current_trial_ = 0;
  double current_time_limit_s_ = 0.0;
  std::uint32_t next_request_ = 1;  // request ids stay unique across trials
  std::unique_ptr<Impl> impl_;
};

}  // namespace cdemo::agent
