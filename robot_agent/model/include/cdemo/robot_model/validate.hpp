#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/sim/scenario.hpp"

// Checks that the perception error model predicts the robot: the same FSM plays the
// same trials (same seeds) once through the rendered cameras and once on the model.
namespace cdemo::robot_model {

struct ValidationConfig {
  int trials = 100;                        // per layout and policy
  std::uint32_t first_trial = 1000;        // trial seeds from here
  std::vector<int> first_slots = {2, 10};  // "slot s first, then HA" policies besides HA
  core::DecisionConfig decision;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct PolicyRun {
  std::vector<double> times;  // time to goal, a failure counted at the trial's limit
  int goals = 0;
  int fouls = 0;
  double wall_s = 0.0;
};

struct ValidationRow {
  std::string layout;
  std::string policy;  // "HA" or "slot s first"
  PolicyRun camera;
  PolicyRun model;
};

// `progress` (may be empty) gets (done, total) trials.
[[nodiscard]] std::vector<ValidationRow> validate_model(
    const std::vector<sim::Scenario>& layouts, const ValidationConfig& config,
    const std::function<void(int, int)>& progress);
[[nodiscard]] std::string format_validation(const std::vector<ValidationRow>& rows);

}  // namespace cdemo::robot_model
