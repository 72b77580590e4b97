#include "cdemo/sim/rollout.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cdemo/sim/policy.hpp"
#include "cdemo/sim/scenario.hpp"
#include "cdemo/sim/simulator.hpp"

namespace cdemo::sim {
namespace {

EvaluatorConfig validated(EvaluatorConfig config) {
  config.validate();
  config.sim.record_trajectory = false;  // rollouts only need the outcome
  return config;
}

}  // namespace

void EvaluatorConfig::validate() const {
  if (action_rollouts < 1 || action_rollouts > 10000) {
    throw core::ConfigError("action_rollouts",
                            "must be in [1, 10000], got " + std::to_string(action_rollouts));
  }
  if (direction_rollouts < 1 || direction_rollouts > 10000) {
    throw core::ConfigError("direction_rollouts",
                            "must be in [1, 10000], got " + std::to_string(direction_rollouts));
  }
  if (!std::isfinite(horizon_s) || horizon_s <= 0.0) {
    throw core::ConfigError("horizon_s",
                            "must be positive seconds, got " + std::to_string(horizon_s));
  }
  if (!std::isfinite(foul_penalty_s) || foul_penalty_s < 0.0) {
    throw core::ConfigError("foul_penalty_s",
                            "must be non-negative seconds, got " + std::to_string(foul_penalty_s));
  }
  if (!std::isfinite(failure_penalty_s) || failure_penalty_s < 0.0) {
    throw core::ConfigError("failure_penalty_s", "must be non-negative seconds, got " +
                                                     std::to_string(failure_penalty_s));
  }
  if (!(ray_step > 0.0) || ray_step > 0.4) {
    throw core::ConfigError("ray_step", "must be in (0, 0.4] rad, got " + std::to_string(ray_step));
  }
  sim.validate();
  decision.validate();
}

ActionEvaluator::ActionEvaluator(EvaluatorConfig config,
                                 std::shared_ptr<const RolloutPlayer> player)
    : config_(validated(std::move(config))),
      player_(std::move(player)),
      selectors_(config_.decision),
      decider_(config_.decision) {}

Evaluation ActionEvaluator::evaluate(const WorldState& truth, core::DecisionPoint point,
                                     core::Choice first, std::uint64_t seed) const {
  return evaluate(
      truth, point, first, seed,
      point == core::DecisionPoint::kAction ? config_.action_rollouts : config_.direction_rollouts);
}

Evaluation ActionEvaluator::evaluate(const WorldState& truth, core::DecisionPoint point,
                                     core::Choice first, std::uint64_t seed, int rollouts) const {
  return evaluate(truth, point, first, seed, rollouts, RolloutSetting{});
}

void ActionEvaluator::play_first(Simulator& sim, core::DecisionPoint point, core::Choice first,
                                 const RolloutSetting& setting) const {
  if (point == core::DecisionPoint::kDribbleDirection) {
    (void)dribble(sim, selectors_.fan(), first.slot);
  } else if (first.action == core::Action::kShoot) {
    (void)shoot(sim);
  } else {
    // Dribble: the direction the robot would pick here (Algorithm 2, or a stored
    // direction correction when the continuation is the corrected policy).
    const core::ObservedState state =
        observe_truth(sim.world(), config_.decision, sim.world().attacker, config_.ray_step);
    const bool corrected = config_.continuation == Continuation::kCorrected;
    const auto decision = decider_.decide(core::DecisionPoint::kDribbleDirection, state,
                                          corrected ? setting.corrections : nullptr);
    (void)dribble(sim, selectors_.fan(), decision.final_choice.slot);
  }
}

void ActionEvaluator::play_continuation(Simulator& sim, int fouls_before_first,
                                        const RolloutSetting& setting) const {
  switch (config_.continuation) {
    case Continuation::kTakingClearShots:
      play_hand_coded_taking_clear_shots(sim, selectors_, config_.ray_step);
      return;
    case Continuation::kHandCoded:
      play_hand_coded(sim, selectors_, config_.ray_step);
      return;
    case Continuation::kCorrected: {
      core::TrialMemory memory;
      if (setting.first_correction_id && sim.fouls() > fouls_before_first) {
        // The evaluated correction's own kick fouled: foul memory withholds it.
        core::Decision used;
        used.point = core::DecisionPoint::kAction;
        used.source = core::DecisionSource::kCorrection;
        used.best_match = core::Match{*setting.first_correction_id, 1.0, {}, -1};
        memory.note(used);
        memory.on_foul();
      }
      play_corrected(sim, decider_, setting.corrections, config_.ray_step, memory);
      return;
    }
  }
}

Evaluation ActionEvaluator::evaluate(const WorldState& truth, core::DecisionPoint point,
                                     core::Choice first, std::uint64_t seed, int rollouts,
                                     const RolloutSetting& setting) const {
  if (rollouts < 1) throw std::invalid_argument("evaluate: rollouts must be >= 1");
  if (point == core::DecisionPoint::kDribbleDirection &&
      (first.slot < 0 || first.slot >= selectors_.fan().count())) {
    throw std::invalid_argument("evaluate: dribble slot " + std::to_string(first.slot) +
                                " is outside the fan of " +
                                std::to_string(selectors_.fan().count()) + " slots");
  }
  const bool to_limit = setting.time_limit_s > 0.0;
  const double limit = to_limit ? std::max(setting.time_limit_s, truth.time_s + 1e-3)
                                : truth.time_s + config_.horizon_s;
  Evaluation result;
  result.choice = first;
  result.n = rollouts;
  result.costs.reserve(static_cast<std::size_t>(rollouts));
  int goals = 0;
  int fouls = 0;
  double cost_sum = 0.0;
  double goal_time_sum = 0.0;
  for (int r = 0; r < rollouts; ++r) {
    const std::uint64_t rollout_seed = trial_seed(seed, static_cast<std::uint32_t>(r));
    Simulator sim(truth, config_.sim, rollout_seed, limit);
    if (player_) {
      player_->play(sim, point, first, setting, rollout_seed);
    } else {
      play_first(sim, point, first, setting);
      play_continuation(sim, 0, setting);
    }
    double cost = config_.foul_penalty_s * sim.fouls();
    fouls += sim.fouls();
    if (sim.outcome() == Outcome::kGoal) {
      const double elapsed = sim.world().time_s - truth.time_s;
      ++goals;
      cost += elapsed;
      goal_time_sum += elapsed;
    } else {
      cost += to_limit ? limit - truth.time_s : failure_cost_s();
    }
    cost_sum += cost;
    result.costs.push_back(cost);
  }
  result.mean_cost_s = cost_sum / rollouts;
  result.success_rate = static_cast<double>(goals) / rollouts;
  result.mean_goal_time_s = goals > 0 ? goal_time_sum / goals : 0.0;
  result.fouls_per_rollout = static_cast<double>(fouls) / rollouts;
  return result;
}

BestChoice ActionEvaluator::best_choice(const WorldState& truth, core::DecisionPoint point,
                                        const std::vector<core::Choice>& candidates,
                                        std::uint64_t seed) const {
  if (candidates.empty()) throw std::invalid_argument("best_choice: no candidates");
  BestChoice best;
  std::size_t best_index = 0;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    best.evaluations.push_back(evaluate(truth, point, candidates[i], seed));
    if (best.evaluations[i].mean_cost_s < best.evaluations[best_index].mean_cost_s) best_index = i;
  }
  best.choice = candidates[best_index];
  return best;
}

std::vector<core::Choice> ActionEvaluator::all_candidates(core::DecisionPoint point) const {
  std::vector<core::Choice> out;
  if (point == core::DecisionPoint::kAction) {
    out.push_back({core::Action::kShoot, -1});
    out.push_back({core::Action::kDribble, -1});
  } else {
    for (int i = 0; i < selectors_.fan().count(); ++i) out.push_back({core::Action::kDribble, i});
  }
  return out;
}

}  // namespace cdemo::sim
