#include "cdemo/experiment/policy_bounds.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cdemo/core/selectors.hpp"
#include "cdemo/core/similarity.hpp"
#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/sim/policy.hpp"
#include "cdemo/util/statistics.hpp"

namespace cdemo::experiment {
namespace {

constexpr int kMaxCycles = 200;  // kicks per trial; a trial's time limit ends it first

// The first kick of a policy, then what it does at every later decision.
struct FixedPolicy {
  enum class First { kHandCoded, kShoot, kSlot } first = First::kHandCoded;
  int slot = -1;
  bool every_clear_shot = false;  // later: shoot exactly where a noiseless shot scores
  std::string name;
};

std::vector<FixedPolicy> policies_to_play(int slot_count) {
  using First = FixedPolicy::First;
  std::vector<FixedPolicy> out{{First::kHandCoded, -1, false, "HA"},
                               {First::kShoot, -1, false, "shoot, then HA"},
                               {First::kHandCoded, -1, true, "HA, then every clear shot"}};
  for (int s = 0; s < slot_count; ++s) {
    out.push_back({First::kSlot, s, false, fmt::format("slot {}, then HA", s)});
    out.push_back({First::kSlot, s, true, fmt::format("slot {}, then every clear shot", s)});
  }
  return out;
}

// Trial t of the run: the same seeds for every policy (common random numbers).
sim::Simulator trial_simulator(const sim::Scenario& scenario, const PolicyBoundsConfig& config,
                               int t) {
  const auto trial = config.first_trial + static_cast<std::uint32_t>(t);
  return sim::Simulator(sim::initial_world(scenario), config.sim,
                        sim::trial_seed(scenario.seed, trial), scenario.time_limit_s);
}

// Plays the policy's first kick; false if the trial ended before a decision.
bool play_first(sim::Simulator& sim, const FixedPolicy& policy,
                const core::HandCodedSelectors& selectors) {
  if (!sim::prepare_decision(sim)) return false;
  switch (policy.first) {
    case FixedPolicy::First::kShoot:
      (void)sim::shoot(sim);
      break;
    case FixedPolicy::First::kSlot:
      (void)sim::dribble(sim, selectors.fan(), policy.slot);
      break;
    case FixedPolicy::First::kHandCoded:
      (void)sim::decide_and_kick(sim, selectors, sim::kDefaultRayStep);
      break;
  }
  return true;
}

PolicyFigure play_policy(const sim::Scenario& scenario, const PolicyBoundsConfig& config,
                         const FixedPolicy& policy, const core::HandCodedSelectors& selectors) {
  std::vector<double> costs;
  int goals = 0;
  int fouls = 0;
  for (int t = 0; t < config.trials; ++t) {
    sim::Simulator sim = trial_simulator(scenario, config, t);
    if (play_first(sim, policy, selectors)) {
      if (policy.every_clear_shot) {
        sim::play_hand_coded_taking_clear_shots(sim, selectors, sim::kDefaultRayStep, kMaxCycles);
      } else {
        sim::play_hand_coded(sim, selectors, sim::kDefaultRayStep, kMaxCycles);
      }
    }
    const bool goal = sim.outcome() == sim::Outcome::kGoal;
    goals += goal ? 1 : 0;
    fouls += sim.fouls();
    costs.push_back(goal ? sim.world().time_s : scenario.time_limit_s);
  }
  const auto stats = util::mean_and_std(costs);
  const double n = static_cast<double>(costs.size());
  PolicyFigure figure;
  figure.policy = policy.name;
  figure.trials = config.trials;
  figure.mean_cost_s = stats.mean;
  figure.half_width_s =
      n > 1 ? util::student_t_quantile(0.975, n - 1.0) * stats.std / std::sqrt(n) : 0.0;
  figure.success = goals / n;
  figure.fouls_per_trial = fouls / n;
  return figure;
}

// The true states at the decision after a first dribble to `slot`, and how many have a
// clear shot.
std::vector<core::ObservedState> states_after(const sim::Scenario& scenario,
                                              const PolicyBoundsConfig& config, int slot,
                                              const core::HandCodedSelectors& selectors,
                                              int& clear) {
  std::vector<core::ObservedState> states;
  clear = 0;
  const FixedPolicy first{FixedPolicy::First::kSlot, slot, false, ""};
  for (int t = 0; t < config.trials; ++t) {
    sim::Simulator sim = trial_simulator(scenario, config, t);
    if (!play_first(sim, first, selectors) || sim.finished() || !sim::prepare_decision(sim)) {
      continue;
    }
    states.push_back(sim::observe_truth(sim.world(), config.decision, sim.world().attacker,
                                        sim::kDefaultRayStep));
    clear += sim::clear_shot(sim) ? 1 : 0;
  }
  return states;
}

// Of the states after the first `stored` (where corrections were given), the share
// whose best stored state is more similar than tau.
std::vector<CoverageFigure> coverage_of(const std::vector<core::ObservedState>& states,
                                        const PolicyBoundsConfig& config) {
  const core::StateSimilarity similarity(config.decision);
  std::vector<CoverageFigure> out;
  for (const int stored : config.stored_counts) {
    const auto k = static_cast<std::size_t>(stored);
    if (states.size() <= k) continue;
    int covered = 0;
    for (std::size_t i = k; i < states.size(); ++i) {
      double best = 0.0;
      for (std::size_t j = 0; j < k; ++j) {
        best = std::max(best, similarity.similarity(states[i], states[j]));
      }
      covered += best > config.decision.tau ? 1 : 0;
    }
    out.push_back({stored, static_cast<double>(covered) / static_cast<double>(states.size() - k)});
  }
  return out;
}

}  // namespace

void PolicyBoundsConfig::validate() const {
  if (trials < 2 || trials > 1'000'000) {
    throw std::invalid_argument("trials: must be in [2, 1000000], got " + std::to_string(trials));
  }
  for (const int k : stored_counts) {
    if (k < 1) {
      throw std::invalid_argument("stored: each count must be at least 1, got " +
                                  std::to_string(k));
    }
  }
  decision.validate();
  sim.validate();
}

PolicyBounds compute_policy_bounds(const sim::Scenario& scenario, const PolicyBoundsConfig& config,
                                   const std::function<bool()>& stop,
                                   const std::function<void(int, int)>& progress) {
  config.validate();
  const core::HandCodedSelectors selectors(config.decision);
  const auto policies = policies_to_play(selectors.fan().count());
  PolicyBounds bounds;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < policies.size(); ++i) {
    if (stop && stop()) return bounds;
    bounds.policies.push_back(play_policy(scenario, config, policies[i], selectors));
    const auto& played = policies[i];
    if (played.first == FixedPolicy::First::kSlot && played.every_clear_shot &&
        bounds.policies.back().mean_cost_s < best_cost) {
      best_cost = bounds.policies.back().mean_cost_s;
      bounds.best_first_slot = played.slot;
    }
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(policies.size()));
  }
  int clear = 0;
  const auto states = states_after(scenario, config, bounds.best_first_slot, selectors, clear);
  bounds.states_after_first = static_cast<int>(states.size());
  bounds.clear_after_first =
      states.empty() ? 0.0 : static_cast<double>(clear) / static_cast<double>(states.size());
  bounds.coverage = coverage_of(states, config);
  return bounds;
}

std::string format_policy_bounds(const std::string& scenario_name, const PolicyBounds& bounds,
                                 double tau) {
  std::string out = fmt::format("{}: fixed policies in the truth-based skills\n", scenario_name);
  out += fmt::format("{:<34} {:>22} {:>8} {:>12}\n", "policy", "time, fail = limit (s)", "success",
                     "fouls/trial");
  for (const auto& p : bounds.policies) {
    out += fmt::format("{:<34} {:>12.1f} +- {:>6.1f} {:>7.1f}% {:>12.2f}\n", p.policy,
                       p.mean_cost_s, p.half_width_s, 100.0 * p.success, p.fouls_per_trial);
  }
  if (bounds.best_first_slot < 0) return out;
  out += fmt::format(
      "after a first dribble to slot {} (the best \"then every clear shot\"): {} decisions, "
      "{:.0f}% with a clear shot\n",
      bounds.best_first_slot, bounds.states_after_first, 100.0 * bounds.clear_after_first);
  for (const auto& c : bounds.coverage) {
    out += fmt::format(
        "  {:>3} corrections stored there: {:.0f}% of later such states match one above tau "
        "{:.2f} (true states; a robot's camera states match less often)\n",
        c.stored, 100.0 * c.covered, tau);
  }
  return out;
}

}  // namespace cdemo::experiment
