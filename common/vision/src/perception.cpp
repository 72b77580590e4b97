#include "cdemo/vision/perception.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cdemo::vision {
namespace {

double bearing_to(const geometry::Pose2& pose, const Eigen::Vector2d& world) {
  const Eigen::Vector2d local = to_robot_frame(pose, world);
  return std::atan2(local.y(), local.x());
}

}  // namespace

GoalView view_opponent_goal(const geometry::Pose2& pose, const geometry::FieldGeometry& field) {
  GoalView view;
  const Eigen::Vector2d centre = field.opponent_goal_centre();
  view.centre_bearing = bearing_to(pose, centre);
  view.centre_distance = (centre - pose.position()).norm();
  // Unwrapped around the centre so that the interval never straddles the +-pi seam.
  const double left =
      view.centre_bearing +
      wrap_angle(bearing_to(pose, field.opponent_left_post()) - view.centre_bearing);
  const double right =
      view.centre_bearing +
      wrap_angle(bearing_to(pose, field.opponent_right_post()) - view.centre_bearing);
  view.left_post_bearing = std::max(left, right);
  view.right_post_bearing = std::min(left, right);
  return view;
}

void goal_flags(const GoalView& goal, const core::SlotFan& fan, std::span<std::uint8_t> flags) {
  if (flags.size() != static_cast<std::size_t>(fan.count())) {
    throw std::invalid_argument("goal_flags: " + std::to_string(flags.size()) +
                                " flags for a fan of " + std::to_string(fan.count()) + " slots");
  }
  for (int i = 0; i < fan.count(); ++i) {
    const double lo = fan.lower_edge(i);
    const double hi = lo + fan.width();
    const bool overlaps = lo <= goal.left_post_bearing && hi >= goal.right_post_bearing;
    flags[static_cast<std::size_t>(i)] = overlaps ? 1 : 0;
  }
}

core::ObservedState make_observed_state(std::span<const float> slot_dist,
                                        const geometry::Pose2& estimated_pose,
                                        const geometry::FieldGeometry& field,
                                        const core::DecisionConfig& config) {
  config.validate();
  if (slot_dist.size() != static_cast<std::size_t>(config.slot_count)) {
    throw std::invalid_argument(
        "make_observed_state: " + std::to_string(slot_dist.size()) +
        " slot distances, expected slot_count = " + std::to_string(config.slot_count));
  }
  if (!std::isfinite(estimated_pose.x) || !std::isfinite(estimated_pose.y) ||
      !std::isfinite(estimated_pose.heading)) {
    throw std::invalid_argument("make_observed_state: the estimated pose must be finite");
  }
  core::ObservedState state;
  const auto max_range = static_cast<float>(config.max_range_m);
  state.slot_dist.reserve(slot_dist.size());
  for (float d : slot_dist)
    state.slot_dist.push_back(std::isnan(d) ? 0.0F : std::clamp(d, 0.0F, max_range));
  state.goal_flags.assign(slot_dist.size(), 0);
  const GoalView goal = view_opponent_goal(estimated_pose, field);
  goal_flags(goal, core::SlotFan(config.slot_count), state.goal_flags);
  state.goal_angle = static_cast<float>(goal.centre_bearing);
  state.goal_dist = static_cast<float>(goal.centre_distance);
  return state;
}

bool ball_in_view(const CameraModel& camera, const CameraPose& pose, const Eigen::Vector2d& ball,
                  double max_range_m) {
  const Eigen::Vector3d centre(ball.x(), ball.y(), geometry::kBallRadius);
  if ((centre - pose.position).norm() > max_range_m) return false;
  return camera.project(pose, centre).has_value();
}

}  // namespace cdemo::vision
