#pragma once

#include <cstdint>
#include <memory>

#include "cdemo/core/reuse.hpp"
#include "cdemo/sim/rollout.hpp"
#include "cdemo/sim/world_state.hpp"
#include "cdemo/station/policy.hpp"

namespace cdemo::station {

// The evaluator as the oracle uses it: rollouts continue with the robot's corrected
// policy, and costs are the experiment's (RolloutSetting::time_limit_s).
[[nodiscard]] inline sim::EvaluatorConfig oracle_evaluator_defaults() {
  sim::EvaluatorConfig config;
  config.continuation = sim::Continuation::kCorrected;
  return config;
}

struct OracleConfig {
  // Screening: simulations per candidate to find the most promising one.
  int rollouts = 40;
  // Validation: fresh simulations of the most promising candidate against what the
  // robot would do anyway, so that the best of many noisy estimates (the winner's
  // curse) does not pass for a real gain.
  int validation_rollouts = 160;
  std::uint64_t seed = 1;  // of the simulations; mixed with the trial seed and time
  // A teacher corrects clear mistakes only: revise when the validated mean gain over
  // the robot's own choice is at least this many seconds ...
  double min_gain_s = 10.0;
  // ... and its one-sided lower confidence bound at this level is above zero.
  double confidence = 0.95;
  // The session's budget of revisions; once spent the teacher approves (0: none).
  int max_revisions = 0;
  // A teacher remembers the situations it has answered. Before giving a correction it
  // checks those where the new correction would change the robot's choice, and gives
  // it only if none of them gets worse by min_gain_s or more. 0 turns the check off.
  int remembered_situations = 400;
  int max_side_effect_checks = 8;  // affected situations simulated per correction
  // A remembered situation counts as affected also when its true state is this similar
  // to the correction's (Algorithm 3), below tau: the robot matches camera states, and
  // those differ from the true ones (median similarity 0.96, 10th percentile 0.37).
  double side_effect_similarity = 0.5;
  // Consistency: where it answered a similar situation before (similarity > tau) with
  // another choice, it repeats that choice unless it is expected to cost more than this
  // (the paper's "shaping": a preference where neither choice is clearly better).
  double consistency_tolerance_s = 5.0;
  // What the robot would do on its own here: false takes the best match the robot
  // reported in its request (its copy of the store, however far it has caught up);
  // true decides it from the oracle's own copy of the corrections it has given (the
  // robot's observed states, numbered in the order given, as the store numbers them
  // in the reproducible demonstration), so the answer does not depend on timing.
  bool own_match_model = false;
  // The evaluator's continuation is the robot's corrected policy (kCorrected) unless
  // set otherwise; its decision config is the robots' (reuse rule included).
  sim::EvaluatorConfig evaluator = oracle_evaluator_defaults();
  // What confirms a screened correction (the validation and the side-effect checks):
  // null plays the simulator's truth-based skills like the screening; a player of the
  // robot's own FSM on a perception error model (robot_agent/model) judges it by what
  // this robot's camera-driven skills do with it (docs/algorithms.md).
  std::shared_ptr<const sim::RolloutPlayer> confirmation_player;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

// Mean and one-sided lower confidence bound (Student t) of paired differences a - b.
struct PairedGain {
  double mean = 0.0;
  double lower = 0.0;
};
[[nodiscard]] PairedGain paired_gain(const std::vector<double>& a, const std::vector<double>& b,
                                     double confidence);

// Why the oracle answered as it did, for logs and tests.
struct OracleVerdict {
  core::Choice robot_choice;  // what the robot would do autonomously here
  core::Choice best;          // the screened best candidate
  double gain_s = 0.0;        // validated mean gain of `best` over robot_choice
  double gain_low_s = 0.0;    // its lower confidence bound
  bool revised = false;
  std::string reason;
};

// Stands in for the paper's human expert in simulated experiments, as an expert would
// teach (docs/algorithms.md, "The oracle teacher"):
//  * it sees the true situation only through the simulator's WorldTruth (as from a
//    motion-capture system), never through the robot's process;
//  * it judges each possible choice by simulating it and then the rest of the trial
//    as the robot will actually play it: the reuse rule over every correction given so
//    far plus the one this answer would add (so a correction that would misfire later
//    in the trial, e.g. after a foul puts the ball back, is judged with that cost);
//  * the cost is the experiment's own: time to goal, a failure counted at the trial's
//    time limit, and a penalty per foul;
//  * it corrects sparingly: only when a fresh, paired validation shows a gain of at
//    least min_gain_s with confidence, and within max_revisions;
//  * it is consistent: the robot's own choice includes its stored corrections, so an
//    earlier correction is overturned only by a validated gain.
// Without the truth it approves.
class OraclePolicy : public Policy {
 public:
  explicit OraclePolicy(OracleConfig config);
  [[nodiscard]] std::optional<Answer> answer(const RequestView& request,
                                             const TruthView* truth) override;
  [[nodiscard]] bool wants_truth() const override { return true; }
  [[nodiscard]] std::string name() const override { return "oracle"; }
  [[nodiscard]] std::string explain_last() const override { return last_.reason; }

  [[nodiscard]] const OracleVerdict& last_verdict() const { return last_; }
  [[nodiscard]] int revisions() const { return revisions_; }
  // The oracle's model of the robots' database: its own corrections, each with the
  // true free space where it was given.
  [[nodiscard]] const core::CorrectionDatabase& model() const { return model_; }

 private:
  [[nodiscard]] core::Choice robot_choice(const RequestView& request) const;
  [[nodiscard]] std::vector<core::Choice> candidates(const RequestView& request) const;
  [[nodiscard]] core::CorrectionDatabase with_correction(const core::ObservedState& state,
                                                         core::DecisionPoint point,
                                                         const core::Choice& choice) const;
  // A situation the oracle has answered, and the choice the robot then carried out.
  struct Situation {
    core::DecisionPoint point = core::DecisionPoint::kAction;
    sim::WorldState world;
    core::ObservedState true_state;
    double time_limit_s = 0.0;
    std::uint64_t seed = 0;
    core::Choice answered;
  };
  [[nodiscard]] OracleVerdict judge(const RequestView& request, const Situation& at);
  [[nodiscard]] Situation situation_of(const RequestView& request, const TruthView& truth) const;
  // Paired gain of `better` over `baseline` at a situation, each continuing with the
  // database it implies (`baseline_db`, and `better_db` for `better`).
  [[nodiscard]] PairedGain validate(const Situation& at, const core::Choice& better,
                                    const core::CorrectionDatabase& better_db,
                                    const core::Choice& baseline,
                                    const core::CorrectionDatabase& baseline_db,
                                    std::uint64_t seed) const;
  // Why correcting `at` to `choice` would hurt a remembered situation, or "".
  [[nodiscard]] std::string side_effects(const Situation& at, const core::Choice& choice,
                                         std::uint64_t seed) const;
  // The other choices answered in the same situation before, the nearest first.
  [[nodiscard]] std::vector<core::Choice> earlier_answers(const Situation& at,
                                                          const core::Choice& robot) const;
  void remember(const core::ObservedState& true_state, core::DecisionPoint point,
                const core::Choice& choice);

  OracleConfig config_;
  std::unique_ptr<sim::ActionEvaluator> evaluator_;
  std::unique_ptr<sim::ActionEvaluator> confirmer_;  // the screening's when null
  core::CorrectiveDecider decider_;
  core::CorrectionDatabase model_;
  // own_match_model: the corrections as the robots store them (observed states).
  core::CorrectionDatabase robot_model_;
  std::uint64_t next_model_id_ = 1;
  int revisions_ = 0;
  OracleVerdict last_;
  std::vector<Situation> seen_;
};

// The simulator's world rebuilt from a WorldTruth (default field and bodies).
[[nodiscard]] sim::WorldState world_from_truth(const TruthView& truth);

}  // namespace cdemo::station
