#include "cdemo/behavior/perception.hpp"

#include <stdexcept>

#include "cdemo/core/free_space.hpp"
#include "cdemo/vision/perception.hpp"

namespace cdemo::behavior {

FreeSpacePerception::FreeSpacePerception(const vision::CameraModel& camera,
                                         const core::DecisionConfig& decision,
                                         const sim::FieldGeometry& field,
                                         const vision::FreeSpaceConfig& config)
    : camera_(camera), decision_(decision), field_(field), accumulator_(camera, decision, config) {}

void FreeSpacePerception::begin() { accumulator_.begin(); }

void FreeSpacePerception::add_frame(const cv::Mat& image, double head_pan, double head_tilt) {
  // Robot-frame camera pose: the detector never needs (or sees) the true pose.
  (void)accumulator_.add_frame(image, camera_.pose_in_robot_frame(head_pan, head_tilt));
}

core::ObservedState FreeSpacePerception::finish(const sim::Pose2& estimated_pose,
                                                std::uint32_t robot_id,
                                                std::int64_t time_ns) const {
  core::ObservedState state;
  accumulator_.finish(state.slot_dist);
  const auto goal = vision::view_opponent_goal(estimated_pose, field_);
  state.goal_flags.assign(state.slot_dist.size(), 0);
  vision::goal_flags(goal, accumulator_.fan(), state.goal_flags);
  state.goal_angle = static_cast<float>(goal.centre_bearing);
  state.goal_dist = static_cast<float>(goal.centre_distance);
  state.robot_id = robot_id;
  state.time_ns = time_ns;
  if (auto valid = core::validate_state(state, decision_); !valid) {
    throw std::logic_error("perception produced an invalid state: " + valid.error().message);
  }
  return state;
}

}  // namespace cdemo::behavior
