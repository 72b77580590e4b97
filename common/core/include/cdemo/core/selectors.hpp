#pragma once

#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/core/types.hpp"

namespace cdemo::core {

// The hand-coded selectors of Section III-D. Inputs are validated states.
class HandCodedSelectors {
 public:
  // Throws ConfigError if the configuration is invalid.
  explicit HandCodedSelectors(DecisionConfig config);

  // Algorithm 1: shoot unless the goal is behind or a goal slot is blocked closer
  // than (1 - gamma) of the goal distance.
  [[nodiscard]] Action select_action(const ObservedState& state) const;

  // Algorithm 2: the slot with the best 0.25/0.5/0.25 neighbour-weighted distance,
  // or the edge slot nearest the goal when the goal is behind.
  [[nodiscard]] int select_dribble_slot(const ObservedState& state) const;

  // Why select_action / select_dribble_slot chose what they chose, in a line for a
  // person (the teacher station shows it beside the proposal).
  [[nodiscard]] std::string explain_action(const ObservedState& state) const;
  [[nodiscard]] std::string explain_dribble_slot(const ObservedState& state) const;

  [[nodiscard]] const DecisionConfig& config() const { return config_; }
  [[nodiscard]] const SlotFan& fan() const { return fan_; }

 private:
  DecisionConfig config_;
  SlotFan fan_;
};

// "The slot pointing towards the center of the goal" under the configured rule, or
// -1 when the goal is behind (or no slot is flagged under kMiddleFlagged).
[[nodiscard]] int goal_slot(const ObservedState& state, const SlotFan& fan, GoalSlotRule rule);

}  // namespace cdemo::core
