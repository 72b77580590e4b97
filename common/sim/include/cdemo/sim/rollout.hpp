#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/core/selectors.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/sim/sim_config.hpp"
#include "cdemo/sim/simulator.hpp"
#include "cdemo/sim/world_state.hpp"

namespace cdemo::sim {

// What the robot does after the evaluated first choice, in a rollout.
enum class Continuation {
  kHandCoded,         // Algorithms 1 and 2 only: a one-step lookahead
  kTakingClearShots,  // hand-coded, but shooting whenever a direct shot is possible
  // What an HA+CD robot does: the reuse rule over RolloutSetting::corrections (the
  // database as it would be after this decision's correction), so that a teacher
  // judges a correction by what the robot will do with it afterwards.
  kCorrected,
};

// What the rollouts of one decision know beyond the world at the decision.
struct RolloutSetting {
  // The trial's time limit in simulated seconds since its start. When > 0 a rollout
  // ends there and a failure costs the time left until it (the experiment's "time to
  // goal, failures counted at the limit"); failure_penalty_s is then not added.
  // 0: rollouts end after horizon_s and a failure costs failure_cost_s().
  double time_limit_s = 0.0;
  // Continuation::kCorrected: the corrections the robot would reuse (null: none).
  const core::CorrectionLookup* corrections = nullptr;
  // The id the evaluated first choice has in `corrections` when it is a correction,
  // so that foul memory withholds it after its own kick fouls.
  std::optional<std::uint64_t> first_correction_id;
  // What the robot perceived at the decision (its request's state), for a RolloutPlayer
  // that plays the robot's own behaviour from there (null: it perceives afresh).
  const core::ObservedState* observed = nullptr;
};

// Plays one rollout from the decision on, in place of the simulator's truth-based
// skills: the first choice's kick, then the rest of the trial. The oracle teacher's
// confirmation plays the robot's own FSM on a perception error model this way
// (robot_agent/model), without the simulator depending on the robot. Must be
// deterministic for a given simulator seed and `seed`; thread-compatible.
class RolloutPlayer {
 public:
  virtual ~RolloutPlayer() = default;
  virtual void play(Simulator& sim, core::DecisionPoint point, const core::Choice& first,
                    const RolloutSetting& setting, std::uint64_t seed) const = 0;
  // For logs and docs: "robot FSM on the perception model", ...
  [[nodiscard]] virtual std::string name() const = 0;
};

struct EvaluatorConfig {
  int action_rollouts = 20;     // per candidate at kAction
  int direction_rollouts = 10;  // per candidate at kDribbleDirection
  double horizon_s = 240.0;     // a rollout without a goal by then failed
  // Cost of a failed rollout (out, missed, own goal, horizon): horizon_s plus this,
  // so that any goal beats any failure.
  double failure_penalty_s = 120.0;
  // Touching a defender breaks the challenge's rule (Section III-A); a teacher would
  // never advise it, so each foul in a rollout costs this much on top of its time.
  double foul_penalty_s = 60.0;
  // A teacher plans past the next kick: "dribble left, then shoot" (Section V) is
  // worth more than "dribble left" followed by the hand-coded second dribble.
  Continuation continuation = Continuation::kTakingClearShots;
  double ray_step = kDefaultRayStep;  // of observe_truth inside rollouts
  SimConfig sim;                      // record_trajectory is turned off inside
  core::DecisionConfig decision;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

struct Evaluation {
  core::Choice choice;
  double mean_cost_s = 0.0;  // mean time to a goal, failures counted as failure_cost_s()
  double success_rate = 0.0;
  double mean_goal_time_s = 0.0;  // over successful rollouts only (0 if none)
  double fouls_per_rollout = 0.0;
  int n = 0;
  std::vector<double> costs;  // per rollout, in seed order (for paired comparisons)
};

struct BestChoice {
  core::Choice choice;
  std::vector<Evaluation> evaluations;  // one per candidate, in order
};

// The oracle teacher's judge: simulates a first choice from the true situation,
// then the hand-coded policy, and reports the expected time to a goal.
class ActionEvaluator {
 public:
  // `player` (may be null: the truth-based skills of policy.hpp) plays each rollout.
  explicit ActionEvaluator(EvaluatorConfig config,
                           std::shared_ptr<const RolloutPlayer> player = nullptr);

  // `truth` is the world at the decision: the robot lined up behind the ball. Rollout
  // r uses trial_seed(seed, r), the same for every candidate (common random numbers).
  // Throws std::invalid_argument for a slot outside the fan at kDribbleDirection.
  [[nodiscard]] Evaluation evaluate(const WorldState& truth, core::DecisionPoint point,
                                    core::Choice first, std::uint64_t seed) const;
  [[nodiscard]] Evaluation evaluate(const WorldState& truth, core::DecisionPoint point,
                                    core::Choice first, std::uint64_t seed, int rollouts) const;
  [[nodiscard]] Evaluation evaluate(const WorldState& truth, core::DecisionPoint point,
                                    core::Choice first, std::uint64_t seed, int rollouts,
                                    const RolloutSetting& setting) const;
  // The candidate with the least mean cost (ties: the first listed). Throws
  // std::invalid_argument for an empty list.
  [[nodiscard]] BestChoice best_choice(const WorldState& truth, core::DecisionPoint point,
                                       const std::vector<core::Choice>& candidates,
                                       std::uint64_t seed) const;
  // Shoot and dribble, or every slot of the fan.
  [[nodiscard]] std::vector<core::Choice> all_candidates(core::DecisionPoint point) const;

  [[nodiscard]] double failure_cost_s() const {
    return config_.horizon_s + config_.failure_penalty_s;
  }
  [[nodiscard]] const EvaluatorConfig& config() const { return config_; }

 private:
  void play_first(Simulator& sim, core::DecisionPoint point, core::Choice first,
                  const RolloutSetting& setting) const;
  void play_continuation(Simulator& sim, int fouls_before_first,
                         const RolloutSetting& setting) const;

  EvaluatorConfig config_;
  std::shared_ptr<const RolloutPlayer> player_;
  core::HandCodedSelectors selectors_;
  core::CorrectiveDecider decider_;
};

}  // namespace cdemo::sim
