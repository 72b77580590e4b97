#pragma once

#include <string>
#include <vector>

#include "cdemo/core/result.hpp"
#include "cdemo/sim/simulator.hpp"
#include "cdemo/sim/world_state.hpp"

namespace cdemo::plot {

struct TrialTrajectory {
  std::vector<sim::TrajectorySegment> segments;
  std::string label;  // e.g. "trial 3: 2:41 goal"
};

// A top-down picture like the paper's Fig. 7: the field, the defenders, and per trial
// (one colour each) dribbles dashed, shots solid and ball replacements thin.
struct PlotInput {
  std::string title;
  sim::FieldGeometry field;
  sim::RobotBody body;
  std::vector<sim::Vec2> defenders;
  sim::Vec2 ball_start = sim::Vec2::Zero();
  sim::Pose2 attacker_start;
  std::vector<TrialTrajectory> trials;
};

// Writes a PNG; the error names the path.
[[nodiscard]] Result<void> write_trajectory_png(const std::string& path, const PlotInput& input);

}  // namespace cdemo::plot
