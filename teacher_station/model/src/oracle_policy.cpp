#include "cdemo/station/oracle_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/util/statistics.hpp"

namespace cdemo::station {
namespace {

OracleConfig prepared(OracleConfig config) {
  config.evaluator.action_rollouts = config.rollouts;
  config.evaluator.direction_rollouts = config.rollouts;
  config.validate();
  return config;
}

std::string fixed1(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", value);
  return buffer;
}

}  // namespace

void OracleConfig::validate() const {
  if (rollouts < 1 || rollouts > 10000) {
    throw core::ConfigError("rollouts", "must be in [1, 10000]");
  }
  if (validation_rollouts < 2 || validation_rollouts > 10000) {
    throw core::ConfigError("validation_rollouts", "must be in [2, 10000]");
  }
  if (!std::isfinite(min_gain_s) || min_gain_s < 0.0) {
    throw core::ConfigError("min_gain_s", "must be non-negative seconds");
  }
  if (!(confidence > 0.5 && confidence < 1.0)) {
    throw core::ConfigError("confidence", "must be in (0.5, 1)");
  }
  if (max_revisions < 0) throw core::ConfigError("max_revisions", "must not be negative");
  evaluator.validate();
}

OraclePolicy::OraclePolicy(OracleConfig config)
    : config_(prepared(std::move(config))),
      evaluator_(std::make_unique<sim::ActionEvaluator>(config_.evaluator)),
      model_(config_.evaluator.decision) {}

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

PairedGain paired_gain(const std::vector<double>& a, const std::vector<double>& b,
                       double confidence) {
  PairedGain out;
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return out;
  std::vector<double> differences(n);
  for (std::size_t i = 0; i < n; ++i) differences[i] = a[i] - b[i];
  const auto stats = util::mean_and_std(differences);
  out.mean = out.lower = stats.mean;
  if (n < 2) return out;
  out.lower = stats.mean - util::student_t_quantile(confidence, static_cast<double>(n - 1)) *
                               stats.std / std::sqrt(static_cast<double>(n));
  return out;
}

core::Choice OraclePolicy::robot_choice(const RequestView& request) const {
  // What the robot does without the teacher: its best stored correction above tau,
  // else its hand-coded choice (the proposal, when that match is below tau).
  if (request.match && request.match->similarity > config_.evaluator.decision.tau) {
    core::Choice c = request.match->choice;
    if (request.point == core::DecisionPoint::kAction) c.slot = -1;
    if (request.point == core::DecisionPoint::kDribbleDirection) c.action = core::Action::kDribble;
    if (request.point == core::DecisionPoint::kAction || request.offers(c.slot)) return c;
  }
  return request.proposal;
}

std::vector<core::Choice> OraclePolicy::candidates(const RequestView& request) const {
  std::vector<core::Choice> out;
  for (const auto& c : evaluator_->all_candidates(request.point)) {
    if (request.point == core::DecisionPoint::kAction || request.offers(c.slot)) {
      out.push_back(c);
    }
  }
  return out;
}

core::CorrectionDatabase OraclePolicy::with_correction(const core::ObservedState& state,
                                                       core::DecisionPoint point,
                                                       const core::Choice& choice) const {
  core::CorrectionDatabase copy = model_;
  core::Correction correction;
  correction.id = next_model_id_;
  correction.point = point;
  correction.state = state;
  correction.choice = choice;
  (void)copy.apply(correction);
  return copy;
}

void OraclePolicy::remember(const core::ObservedState& true_state, core::DecisionPoint point,
                            const core::Choice& choice) {
  core::Correction correction;
  correction.id = next_model_id_++;
  correction.point = point;
  correction.state = true_state;
  correction.choice = choice;
  (void)model_.apply(correction);
}

OracleVerdict OraclePolicy::judge(const RequestView& request, const TruthView& truth,
                                  const core::ObservedState& true_state) {
  OracleVerdict verdict;
  verdict.robot_choice = robot_choice(request);
  const sim::WorldState world = world_from_truth(truth);
  // Same seeds for every candidate (common random numbers), different per decision.
  // They come from the trial's seed and simulated time, not the request id (which
  // holds a per-process nonce), so that a rerun with the same seeds gets the same advice.
  const auto time_ms = static_cast<std::uint64_t>(std::llround(truth.elapsed_s * 1000.0));
  const std::uint64_t seed = config_.seed ^ (truth.seed * 0x9E3779B97F4A7C15ULL) ^
                             (time_ms << 1U) ^ static_cast<std::uint64_t>(request.point);
  auto setting_for = [&](const core::Choice& c, core::CorrectionDatabase& storage) {
    sim::RolloutSetting setting;
    setting.time_limit_s = truth.time_limit_s;
    if (c == verdict.robot_choice) {
      setting.corrections = &model_;
    } else {
      storage = with_correction(true_state, request.point, c);
      setting.corrections = &storage;
      setting.first_correction_id = next_model_id_;
    }
    return setting;
  };
  double best_cost = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates(request)) {
    core::CorrectionDatabase storage(config_.evaluator.decision);
    const auto e = evaluator_->evaluate(world, request.point, c, seed, config_.rollouts,
                                        setting_for(c, storage));
    if (e.mean_cost_s < best_cost) {
      best_cost = e.mean_cost_s;
      verdict.best = c;
    }
  }
  if (verdict.best == verdict.robot_choice) {
    verdict.reason = "the robot's own choice is the best candidate";
    return verdict;
  }
  // Validation on fresh seeds: is the screened winner really better than what the
  // robot does anyway?
  const std::uint64_t fresh = seed ^ 0xD1B54A32D192ED03ULL;
  core::CorrectionDatabase best_storage(config_.evaluator.decision);
  core::CorrectionDatabase own_storage(config_.evaluator.decision);
  const auto best = evaluator_->evaluate(world, request.point, verdict.best, fresh,
                                         config_.validation_rollouts,
                                         setting_for(verdict.best, best_storage));
  const auto own = evaluator_->evaluate(world, request.point, verdict.robot_choice, fresh,
                                        config_.validation_rollouts,
                                        setting_for(verdict.robot_choice, own_storage));
  const auto gain = paired_gain(own.costs, best.costs, config_.confidence);
  verdict.gain_s = gain.mean;
  verdict.gain_low_s = gain.lower;
  verdict.revised = gain.mean >= config_.min_gain_s && gain.lower > 0.0;
  verdict.reason = core::describe(request.point, verdict.best) + " saves " + fixed1(gain.mean) +
                   " s (lower bound " + fixed1(gain.lower) + " s) over " +
                   core::describe(request.point, verdict.robot_choice) +
                   (verdict.revised ? "" : ": not a clear mistake");
  return verdict;
}

std::optional<Answer> OraclePolicy::answer(const RequestView& request, const TruthView* truth) {
  Answer approve{request.robot_id, request.request_id, false, {}};
  last_ = OracleVerdict{};
  if (truth == nullptr) {
    last_.reason = "no world truth";
    return approve;
  }
  const sim::WorldState world = world_from_truth(*truth);
  const core::ObservedState true_state = sim::observe_truth(
      world, config_.evaluator.decision, world.attacker, config_.evaluator.ray_step);
  if (config_.max_revisions > 0 && revisions_ >= config_.max_revisions) {
    last_.robot_choice = robot_choice(request);
    last_.reason = "the session's budget of revisions is spent";
    return approve;
  }
  last_ = judge(request, *truth, true_state);
  // Unless a revision is validated the robot's own choice stands. In a demo session
  // that proposes the hand-coded choice, a stored correction may overrule the
  // proposal on its own; repeating it keeps the demonstration on the states the
  // corrected robot will meet.
  // A validated revision is sent even when it equals the proposal: then it overrules
  // a stored correction that would misfire here (a demo robot proposes its hand-coded
  // choice), and only a stored correction does that.
  const core::Choice chosen = last_.revised ? last_.best : last_.robot_choice;
  if (!last_.revised && chosen == request.proposal) return approve;
  ++revisions_;
  remember(true_state, request.point, chosen);
  return Answer{request.robot_id, request.request_id, true, chosen};
}

}  // namespace cdemo::station
