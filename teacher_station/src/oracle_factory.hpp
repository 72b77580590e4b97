#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/station/policy.hpp"

namespace cdemo::station_app {

// The oracle teacher's command-line knobs (station::OracleConfig has the meaning).
struct OracleOptions {
  int rollouts = 40;
  int validation_rollouts = 160;
  double min_gain_s = 10.0;
  int max_revisions = 0;
  std::uint64_t seed = 1;
  bool own_match_model = false;  // OracleConfig::own_match_model
  // What confirms a correction: "robot" (the robot's FSM on the perception error model,
  // robot_agent/model) or "truth" (the simulator's truth-based skills, as screening).
  std::string confirm_skills = "robot";
};

// The oracle policy, or why it cannot be made.
[[nodiscard]] Result<std::unique_ptr<station::Policy>> make_oracle(
    const core::DecisionConfig& config, const OracleOptions& options);

}  // namespace cdemo::station_app
