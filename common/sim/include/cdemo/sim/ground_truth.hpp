#pragma once

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/sim/world_state.hpp"

namespace cdemo::sim {

inline constexpr double kDefaultRayStep = 0.5 * 3.14159265358979323846 / 180.0;  // 0.5 deg

// The free-space state a perfect sensor would report at `viewpoint`: for each of the
// config.slot_count slots over the 180 deg in front of the viewpoint heading (slot 0
// the rightmost), the distance to the nearest obstacle seen by rays cast every
// `ray_step` within the slot's sector, capped at config.max_range_m. Obstacles:
// defenders (circles of body.radius), goal posts, the goals' side and back nets, and
// the end of the green carpet (field lines + carpet_border). Goal flags mark slots
// overlapping the bearing interval between the opponent posts; goal_angle/goal_dist
// are the bearing (in (-pi, pi]) and range of the opponent goal centre.
// The result passes core::validate_state.
[[nodiscard]] core::ObservedState observe_truth(const WorldState& world,
                                                const core::DecisionConfig& config,
                                                const Pose2& viewpoint,
                                                double ray_step = kDefaultRayStep);

}  // namespace cdemo::sim
