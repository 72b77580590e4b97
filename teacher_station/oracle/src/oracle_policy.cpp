#include "cdemo/oracle/oracle_policy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/similarity.hpp"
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
  if (remembered_situations < 0) {
    throw core::ConfigError("remembered_situations", "must not be negative");
  }
  if (max_side_effect_checks < 0) {
    throw core::ConfigError("max_side_effect_checks", "must not be negative");
  }
  if (!(side_effect_similarity >= 0.0 && side_effect_similarity <= 1.0)) {
    throw core::ConfigError("side_effect_similarity", "must be in [0, 1]");
  }
  if (!std::isfinite(consistency_tolerance_s) || consistency_tolerance_s < 0.0) {
    throw core::ConfigError("consistency_tolerance_s", "must be non-negative seconds");
  }
  evaluator.validate();
}

OraclePolicy::OraclePolicy(OracleConfig config)
    : config_(prepared(std::move(config))),
      evaluator_(std::make_unique<sim::ActionEvaluator>(config_.evaluator)),
      confirmer_(config_.confirmation_player ? std::make_unique<sim::ActionEvaluator>(
                                                   config_.evaluator, config_.confirmation_player)
                                             : nullptr),
      decider_(config_.evaluator.decision),
      model_(config_.evaluator.decision),
      robot_model_(config_.evaluator.decision) {}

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
  if (config_.own_match_model) {
    const auto decided = decider_.decide(request.point, request.state, &robot_model_);
    if (decided.source == core::DecisionSource::kCorrection &&
        (request.point == core::DecisionPoint::kAction ||
         request.offers(decided.final_choice.slot))) {
      return decided.final_choice;
    }
    return request.proposal;
  }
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

OraclePolicy::Situation OraclePolicy::situation_of(const RequestView& request,
                                                   const TruthView& truth) const {
  Situation at;
  at.point = request.point;
  at.world = world_from_truth(truth);
  at.true_state = sim::observe_truth(at.world, config_.evaluator.decision, at.world.attacker,
                                     config_.evaluator.ray_step);
  at.time_limit_s = truth.time_limit_s;
  // Same seeds for every candidate (common random numbers), different per decision.
  // They come from the trial's seed and simulated time, not the request id (which
  // holds a per-process nonce), so that a rerun with the same seeds gets the same advice.
  const auto time_ms = static_cast<std::uint64_t>(std::llround(truth.elapsed_s * 1000.0));
  at.seed = config_.seed ^ (truth.seed * 0x9E3779B97F4A7C15ULL) ^ (time_ms << 1U) ^
            static_cast<std::uint64_t>(request.point);
  return at;
}

PairedGain OraclePolicy::validate(const Situation& at, const core::Choice& better,
                                  const core::CorrectionDatabase& better_db,
                                  const core::Choice& baseline,
                                  const core::CorrectionDatabase& baseline_db,
                                  std::uint64_t seed) const {
  auto setting = [&](const core::CorrectionDatabase& db) {
    sim::RolloutSetting s;
    s.time_limit_s = at.time_limit_s;
    s.corrections = &db;
    if (&db != &model_) s.first_correction_id = next_model_id_;
    return s;
  };
  const sim::ActionEvaluator& confirmer = confirmer_ ? *confirmer_ : *evaluator_;
  const auto b = confirmer.evaluate(at.world, at.point, better, seed, config_.validation_rollouts,
                                    setting(better_db));
  const auto a = confirmer.evaluate(at.world, at.point, baseline, seed, config_.validation_rollouts,
                                    setting(baseline_db));
  return paired_gain(a.costs, b.costs, config_.confidence);
}

std::string OraclePolicy::side_effects(const Situation& at, const core::Choice& choice,
                                       std::uint64_t seed) const {
  if (config_.remembered_situations == 0) return {};
  const auto after_db = with_correction(at.true_state, at.point, choice);
  const core::StateSimilarity similarity(config_.evaluator.decision);
  int checks = 0;
  for (auto it = seen_.rbegin(); it != seen_.rend(); ++it) {
    if (it->point != at.point) continue;
    const auto before = decider_.decide(at.point, it->true_state, &model_).final_choice;
    auto after = decider_.decide(at.point, it->true_state, &after_db).final_choice;
    // The robot matches what its camera sees, not the truth the oracle compares: a
    // state merely close to this one (side_effect_similarity) may fire the correction.
    if (after == before &&
        similarity.similarity(it->true_state, at.true_state) > config_.side_effect_similarity) {
      after = choice;
    }
    if (before == after) continue;
    if (++checks > config_.max_side_effect_checks) break;
    const auto loss = validate(*it, before, model_, after, after_db, seed ^ it->seed);
    if (loss.mean >= config_.min_gain_s) {
      return "it would cost " + fixed1(loss.mean) + " s where the robot met a similar state at " +
             fixed1(it->world.time_s) + " s (" + core::describe(at.point, before) + " -> " +
             core::describe(at.point, after) + ")";
    }
  }
  return {};
}

namespace {

// Whether a teacher watching the field would call two situations "the same again":
// the same defenders, the ball within a stride and the robot facing about the same way.
// Teachers recognise the field, not slot distances: heading noise alone moves the
// slots of two starts of one case further apart than tau allows.
double situation_distance(const sim::WorldState& a, const sim::WorldState& b) {
  if (a.defenders.size() != b.defenders.size()) return -1.0;
  for (std::size_t i = 0; i < a.defenders.size(); ++i) {
    if ((a.defenders[i].position - b.defenders[i].position).norm() > 0.05) return -1.0;
  }
  constexpr double kBallRadius = 0.3;      // m
  constexpr double kHeadingRadius = 0.35;  // rad, 20 degrees
  const double ball = (a.ball - b.ball).norm() / kBallRadius;
  const double heading =
      std::abs(sim::normalize_angle(a.attacker.heading - b.attacker.heading)) / kHeadingRadius;
  const double d = std::max(ball, heading);
  return d <= 1.0 ? d : -1.0;
}

}  // namespace

std::vector<core::Choice> OraclePolicy::earlier_answers(const Situation& at,
                                                        const core::Choice& robot) const {
  std::vector<std::pair<double, core::Choice>> found;
  for (const auto& s : seen_) {
    if (s.point != at.point || s.answered == robot) continue;
    const double d = situation_distance(at.world, s.world);
    if (d < 0.0) continue;
    auto it = std::find_if(found.begin(), found.end(),
                           [&](const auto& f) { return f.second == s.answered; });
    if (it == found.end()) {
      found.emplace_back(d, s.answered);
    } else {
      it->first = std::min(it->first, d);
    }
  }
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<core::Choice> out;
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

OracleVerdict OraclePolicy::judge(const RequestView& request, const Situation& at) {
  OracleVerdict verdict;
  verdict.robot_choice = robot_choice(request);
  double best_cost = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates(request)) {
    sim::RolloutSetting setting;
    setting.time_limit_s = at.time_limit_s;
    core::CorrectionDatabase storage(config_.evaluator.decision);
    if (c == verdict.robot_choice) {
      setting.corrections = &model_;
    } else {
      storage = with_correction(at.true_state, at.point, c);
      setting.corrections = &storage;
      setting.first_correction_id = next_model_id_;
    }
    const auto e = evaluator_->evaluate(at.world, at.point, c, at.seed, config_.rollouts, setting);
    if (e.mean_cost_s < best_cost) {
      best_cost = e.mean_cost_s;
      verdict.best = c;
    }
  }
  // Validation on fresh seeds: is the screened winner really better than what the
  // robot does anyway, here and where else the correction would apply?
  const std::uint64_t fresh = at.seed ^ 0xD1B54A32D192ED03ULL;
  if (verdict.best != verdict.robot_choice) {
    const auto gain =
        validate(at, verdict.best, with_correction(at.true_state, at.point, verdict.best),
                 verdict.robot_choice, model_, fresh);
    verdict.gain_s = gain.mean;
    verdict.gain_low_s = gain.lower;
    verdict.reason = core::describe(at.point, verdict.best) + " saves " + fixed1(gain.mean) +
                     " s (lower bound " + fixed1(gain.lower) + " s) over " +
                     core::describe(at.point, verdict.robot_choice);
    // A clear mistake: confidently at least min_gain_s worse than the best choice.
    if (gain.lower >= config_.min_gain_s) {
      const auto harm = side_effects(at, verdict.best, fresh);
      verdict.revised = harm.empty();
      if (!harm.empty()) verdict.reason += ", but " + harm;
      if (verdict.revised) return verdict;
    } else {
      verdict.reason += ": not a clear mistake";
    }
  } else {
    verdict.reason = "the robot's own choice is the best candidate";
  }
  // Consistency: keep to an answer given in the same situation before (the nearest
  // first), unless it is confidently worse by more than the tolerance or would hurt
  // elsewhere.
  for (const auto& earlier : earlier_answers(at, verdict.robot_choice)) {
    const auto gain = validate(at, earlier, with_correction(at.true_state, at.point, earlier),
                               verdict.robot_choice, model_, fresh ^ 0x5851F42D4C957F2DULL);
    const double upper = 2.0 * gain.mean - gain.lower;
    const std::string harm = upper >= -config_.consistency_tolerance_s
                                 ? side_effects(at, earlier, fresh)
                                 : "it costs " + fixed1(-gain.mean) + " s";
    if (!harm.empty()) {
      verdict.reason +=
          "; earlier answer " + core::describe(at.point, earlier) + " not kept: " + harm;
      continue;
    }
    verdict.best = earlier;
    verdict.gain_s = gain.mean;
    verdict.gain_low_s = gain.lower;
    verdict.revised = true;
    verdict.reason = "keeps to its earlier answer " + core::describe(at.point, earlier) +
                     " in the same situation (" + fixed1(gain.mean) + " s)";
    break;
  }
  return verdict;
}

std::optional<Answer> OraclePolicy::answer(const RequestView& request, const TruthView* truth) {
  Answer approve{request.robot_id, request.request_id, request.incarnation, false, {}};
  last_ = OracleVerdict{};
  if (truth == nullptr) {
    last_.reason = "no world truth";
    return approve;
  }
  Situation at = situation_of(request, *truth);
  if (config_.max_revisions > 0 && revisions_ >= config_.max_revisions) {
    last_.robot_choice = robot_choice(request);
    last_.reason = "the session's budget of revisions is spent";
    return approve;
  }
  last_ = judge(request, at);
  {
    const core::StateSimilarity similarity(config_.evaluator.decision);
    last_.reason += "; at " + fixed1(at.world.time_s) + " s; vision/truth similarity " +
                    fixed1(100.0 * similarity.similarity(request.state, at.true_state)) + "%";
  }
  // Unless a revision is validated the robot's own choice stands. In a demo session
  // that proposes the hand-coded choice, a stored correction may overrule the
  // proposal on its own; repeating it keeps the demonstration on the states the
  // corrected robot will meet. A validated revision is sent even when it equals the
  // proposal: then it overrules a stored correction that would misfire here, and only
  // a stored correction does that.
  const core::Choice chosen = last_.revised ? last_.best : last_.robot_choice;
  at.answered = chosen;
  seen_.push_back(at);
  if (seen_.size() > static_cast<std::size_t>(config_.remembered_situations)) {
    seen_.erase(seen_.begin());
  }
  if (!last_.revised && chosen == request.proposal) return approve;
  ++revisions_;
  {
    core::Correction stored;
    stored.id = static_cast<std::uint64_t>(revisions_);
    stored.point = request.point;
    stored.state = request.state;
    stored.choice = chosen;
    (void)robot_model_.apply(stored);
  }
  remember(at.true_state, request.point, chosen);
  return Answer{request.robot_id, request.request_id, request.incarnation, true, chosen};
}

}  // namespace cdemo::station
