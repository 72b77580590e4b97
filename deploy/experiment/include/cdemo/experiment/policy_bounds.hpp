#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/sim/scenario.hpp"
#include "cdemo/sim/sim_config.hpp"

namespace cdemo::experiment {

// What teaching could achieve on a layout at best: fixed policies played in the
// simulator's truth-based skills (the oracle's rollouts), and how often later states
// would find a stored correction above tau. docs/results.md uses it to show why a case
// can or cannot improve within the paper's budget.
struct PolicyBoundsConfig {
  int trials = 400;                   // per policy, common random numbers across policies
  std::uint32_t first_trial = 20000;  // trial seeds from here (apart from demo and eval)
  // Corrections stored, for coverage; a count with too few states after it is left out.
  std::vector<int> stored_counts = {3, 6, 9, 15, 30};
  core::DecisionConfig decision;
  sim::SimConfig sim;

  // Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

struct PolicyFigure {
  std::string policy;
  double mean_cost_s = 0.0;   // time to goal, failures counted at the trial's limit
  double half_width_s = 0.0;  // of its 95% interval (Student t)
  double success = 0.0;       // share of goals
  double fouls_per_trial = 0.0;
  int trials = 0;
};

struct CoverageFigure {
  int stored = 0;        // corrections stored at the states after the first dribble
  double covered = 0.0;  // share of later such states with one above tau
};

struct PolicyBounds {
  std::vector<PolicyFigure> policies;  // HA first
  int best_first_slot = -1;            // of "slot s, then every clear shot"
  int states_after_first = 0;          // decisions after that first dribble
  double clear_after_first = 0.0;      // share of them with a clear shot
  std::vector<CoverageFigure> coverage;
};

// Throws std::invalid_argument for an invalid config. `stop` is polled between
// policies (true: return what is done); `progress` gets (done, total) policies.
[[nodiscard]] PolicyBounds compute_policy_bounds(const sim::Scenario& scenario,
                                                 const PolicyBoundsConfig& config,
                                                 const std::function<bool()>& stop,
                                                 const std::function<void(int, int)>& progress);

// The table and the coverage lines, as text.
[[nodiscard]] std::string format_policy_bounds(const std::string& scenario_name,
                                               const PolicyBounds& bounds, double tau);

}  // namespace cdemo::experiment
