#pragma once

#include <cstdint>
#include <span>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/geometry/field.hpp"
#include "cdemo/vision/camera.hpp"

// The parts of the robot's world model the decision core needs besides free space: the
// goal flags derived from an estimated pose (localisation's stand-in, which reads the
// true pose, is the simulator's sim::PoseEstimator), and a geometric ball detector.
namespace cdemo::vision {

// The opponent goal as seen from a pose: centre bearing and distance, and the bearings of
// the two posts (left >= right, unwrapped around the centre bearing).
struct GoalView {
  double centre_bearing = 0.0;  // radians in [-pi, pi]
  double centre_distance = 0.0;
  double left_post_bearing = 0.0;
  double right_post_bearing = 0.0;
};

[[nodiscard]] GoalView view_opponent_goal(const geometry::Pose2& pose,
                                          const geometry::FieldGeometry& field);

// 1 for each slot whose sector overlaps the angular interval between the opponent posts.
// `flags` must have fan.count() entries (std::invalid_argument otherwise).
void goal_flags(const GoalView& goal, const core::SlotFan& fan, std::span<std::uint8_t> flags);

// The full observed state from the merged slot distances and the ESTIMATED pose. Slot
// distances are clamped into [0, max_range_m] (NaN becomes 0, the cautious reading);
// throws std::invalid_argument if there are not config.slot_count of them. The result
// passes core::validate_state.
[[nodiscard]] core::ObservedState make_observed_state(std::span<const float> slot_dist,
                                                      const geometry::Pose2& estimated_pose,
                                                      const geometry::FieldGeometry& field,
                                                      const core::DecisionConfig& config);

// Beyond this the ball is a few pixels wide and a colour-blob detector would miss it.
inline constexpr double kBallDetectionRangeM = 4.0;

// Whether the camera would see the ball: its centre in front of the camera, projecting
// inside the image, and within `max_range_m` of the camera. Purely geometric: occlusion
// by robots is ignored.
[[nodiscard]] bool ball_in_view(const CameraModel& camera, const CameraPose& pose,
                                const Eigen::Vector2d& ball,
                                double max_range_m = kBallDetectionRangeM);

}  // namespace cdemo::vision
