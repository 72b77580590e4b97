#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cdemo/core/result.hpp"
#include "cdemo/sim/scenario.hpp"

// Layouts for the robustness sweep (docs/simulation.md, "Robustness sweep"): the start
// moved about one scenario's ball, the ball next to the things that hide or block it, and
// random layouts from a seeded generator. Every layout is checked as a scenario file would
// be (parse_scenario of its own YAML), so a layout that ran can be written out and run
// again with robot_agent --scenario.
namespace cdemo::sweep {

// The attacker at `distance` from the base's ball, on the line from its base start to the
// ball, turned so that the ball lies at `bearing` (radians, 0 ahead, positive left).
// Positions off the field or on a defender are left out.
struct StartSweep {
  double from_m = 0.2;
  double to_m = 3.0;
  double step_m = 0.01;
  std::vector<double> bearings = {0.0};
};
[[nodiscard]] std::vector<sim::Scenario> start_sweep(const sim::Scenario& base,
                                                     const StartSweep& sweep);

// The base's ball moved next to each side line, the opponent goal line beside the goal,
// each defender (four sides) and each opponent goal post; the attacker 1 m behind the
// ball towards its own goal, facing it.
[[nodiscard]] std::vector<sim::Scenario> near_features(const sim::Scenario& base);

// Random layouts: three defenders in the opponent half at least `min_spacing_m` apart,
// the ball anywhere inside the lines (0.2 m in), the attacker 0.3-2 m from it with any
// heading. Two metres because the first decision is due within 60 s: at the 2010 walk's
// 0.08 m/s, a start 3 m from a ball behind the robot needs about 10 s to turn, 38 s to
// walk and 11 s to line up and scan, before it has looked for the ball at all. Layout i has seed
// splitmix(seed, i), which is also its scenario seed.
struct RandomLayouts {
  int count = 200;
  std::uint64_t seed = 1;
  double min_spacing_m = 0.5;
  int defenders = 3;
  double min_distance_m = 0.3;  // attacker to ball
  double max_distance_m = 2.0;
};
[[nodiscard]] std::vector<sim::Scenario> random_layouts(const RandomLayouts& config);
[[nodiscard]] sim::Scenario random_layout(std::uint64_t layout_seed, const RandomLayouts& config);

// The scenario as a scenarios/*.yaml file; parse_scenario() reads it back equal.
[[nodiscard]] std::string scenario_to_yaml(const sim::Scenario& scenario);
// True when the scenario passes the checks a file would (on-field, no overlaps).
[[nodiscard]] Result<sim::Scenario> checked(const sim::Scenario& scenario);

}  // namespace cdemo::sweep
