#include "cdemo/station/oracle_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::station {

void OracleConfig::validate() const {
  if (rollouts < 1 || rollouts > 10000)
    throw core::ConfigError("rollouts", "must be in [1, 10000]");
  if (!std::isfinite(min_gain_s) || min_gain_s < 0.0) {
    throw core::ConfigError("min_gain_s", "must be non-negative seconds");
  }
  if (!std::isfinite(consistency_similarity) || consistency_similarity < 0.0 ||
      consistency_similarity > 1.0) {
    throw core::ConfigError("consistency_similarity", "must be in [0, 1]");
  }
  evaluator.validate();
}

OraclePolicy::OraclePolicy(OracleConfig config) : config_(std::move(config)) {
  config_.evaluator.action_rollouts = config_.rollouts;
  config_.evaluator.direction_rollouts = config_.rollouts;
  config_.validate();
  evaluator_ = std::make_unique<sim::ActionEvaluator>(config_.evaluator);
}

sim::WorldState world_from_truth(const TruthView& truth) {
  sim::WorldState world;
  world.attacker = sim::Pose2{truth.attacker_x, truth.attacker_y, truth.attacker_heading};
  world.ball = sim::Vec2(truth.ball_x, truth.ball_y);
  for (std::size_t i = 0; i < truth.defender_x.size() && i < truth.defender_y.size(); ++i) {
    sim::Defender defender;
    defender.position = sim::Vec2(truth.defender_x[i], truth.defender_y[i]);
    // Facing the attacker, as the scenarios place them.
    defender.heading =
        std::atan2(truth.attacker_y - truth.defender_y[i], truth.attacker_x - truth.defender_x[i]);
    world.defenders.push_back(defender);
  }
  world.time_s = truth.elapsed_s;
  return world;
}

std::optional<Answer> OraclePolicy::answer(const RequestView& request, const TruthView* truth) {
  Answer approve{request.robot_id, request.request_id, false, {}};
  if (truth == nullptr) return approve;
  std::vector<core::Choice> candidates{request.proposal};
  if (request.point == core::DecisionPoint::kAction) {
    candidates.push_back(core::Choice{request.proposal.action == core::Action::kShoot
                                          ? core::Action::kDribble
                                          : core::Action::kShoot,
                                      -1});
  } else {
    for (int slot : request.offered_slots) {
      if (slot != request.proposal.slot) candidates.push_back({core::Action::kDribble, slot});
    }
  }
  // Earlier advice for (nearly) this state, if any, is a candidate too.
  std::optional<core::Choice> earlier;
  if (request.match && request.match->similarity > config_.consistency_similarity) {
    core::Choice c = request.match->choice;
    if (request.point == core::DecisionPoint::kAction) c.slot = -1;
    earlier = c;
    if (std::find(candidates.begin(), candidates.end(), c) == candidates.end()) {
      candidates.push_back(c);
    }
  }
  // Same seed for every candidate (common random numbers), different per decision. It
  // comes from the trial's seed and simulated time, not the request id (which holds a
  // per-process nonce), so that a rerun with the same seeds gets the same advice.
  const auto time_ms = static_cast<std::uint64_t>(std::llround(truth->elapsed_s * 1000.0));
  const std::uint64_t seed = config_.seed ^ (truth->seed * 0x9E3779B97F4A7C15ULL) ^
                             (time_ms << 1U) ^ static_cast<std::uint64_t>(request.point);
  const auto best =
      evaluator_->best_choice(world_from_truth(*truth), request.point, candidates, seed);
  auto cost_of = [&](const core::Choice& c) {
    for (const auto& e : best.evaluations) {
      if (e.choice == c) return e.mean_cost_s;
    }
    return std::numeric_limits<double>::infinity();
  };
  // The default answer: the earlier advice if there is one, else the robot's proposal.
  const core::Choice baseline = earlier.value_or(request.proposal);
  core::Choice chosen = baseline;
  if (cost_of(best.choice) < cost_of(baseline) - config_.min_gain_s) chosen = best.choice;
  if (chosen == request.proposal) return approve;
  return Answer{request.robot_id, request.request_id, true, chosen};
}

}  // namespace cdemo::station
