#include "cdemo/behavior/perception.hpp"

#include <stdexcept>

#include "cdemo/core/free_space.hpp"
#include "cdemo/vision/perception.hpp"

namespace cdemo::behavior {

VisionFreeSpace::VisionFreeSpace(const vision::CameraModel& camera,
                                 const core::DecisionConfig& decision,
                                 const vision::FreeSpaceConfig& config)
    : camera_(camera), accumulator_(camera, decision, config) {}

void VisionFreeSpace::add_frame(const cv::Mat& image, double head_pan, double head_tilt) {
  // Robot-frame camera pose: the detector never needs (or sees) the true pose.
  (void)accumulator_.add_frame(image, camera_.pose_in_robot_frame(head_pan, head_tilt));
}

VisionBallPercepts::VisionBallPercepts(const vision::CameraModel& top,
                                       const vision::CameraModel& bottom,
                                       const vision::BallDetectorConfig& detector)
    : top_(top, detector), bottom_(bottom, detector) {}

std::optional<vision::BallPercept> VisionBallPercepts::detect(const cv::Mat& image,
                                                              hardware::CameraId camera,
                                                              double head_pan, double head_tilt) {
  vision::BallDetector& detector = camera == hardware::CameraId::kTop ? top_ : bottom_;
  // Robot-frame camera pose, as for free space: the percept comes out in the robot frame.
  return detector.detect(image, detector.camera().pose_in_robot_frame(head_pan, head_tilt));
}

FreeSpacePerception::FreeSpacePerception(const vision::CameraModel& camera,
                                         const core::DecisionConfig& decision,
                                         const geometry::FieldGeometry& field,
                                         const vision::FreeSpaceConfig& config)
    : FreeSpacePerception(std::make_unique<VisionFreeSpace>(camera, decision, config), decision,
                          field) {}

FreeSpacePerception::FreeSpacePerception(std::unique_ptr<FreeSpaceSource> source,
                                         const core::DecisionConfig& decision,
                                         const geometry::FieldGeometry& field)
    : source_(std::move(source)), decision_(decision), field_(field), fan_(decision.slot_count) {
  if (!source_) throw std::invalid_argument("FreeSpacePerception: the source must not be null");
}

core::ObservedState FreeSpacePerception::finish(const geometry::Pose2& estimated_pose,
                                                std::uint32_t robot_id,
                                                std::int64_t time_ns) const {
  core::ObservedState state;
  source_->finish(state.slot_dist);
  const auto goal = vision::view_opponent_goal(estimated_pose, field_);
  state.goal_flags.assign(state.slot_dist.size(), 0);
  vision::goal_flags(goal, fan_, state.goal_flags);
  state.goal_angle = static_cast<float>(goal.centre_bearing);
  state.goal_dist = static_cast<float>(goal.centre_distance);
  state.robot_id = robot_id;
  state.time_ns = time_ns;
  if (auto valid = core::validate_state(state, decision_); !valid) {
    throw std::logic_error("perception produced an invalid state: " + valid.error().message);
  }
  return state;
}

BallPerception::BallPerception(const vision::CameraModel& top, const vision::CameraModel& bottom,
                               const vision::BallDetectorConfig& detector,
                               const vision::BallFilterConfig& filter)
    : BallPerception(std::make_unique<VisionBallPercepts>(top, bottom, detector), filter) {}

BallPerception::BallPerception(std::unique_ptr<BallPerceptSource> source,
                               const vision::BallFilterConfig& filter)
    : source_(std::move(source)), filter_(filter) {
  if (!source_) throw std::invalid_argument("BallPerception: the source must not be null");
}

bool BallPerception::restart_at_last_percept() {
  if (!last_percept_) return false;
  filter_.reset();
  return filter_.update(*last_percept_);
}

bool BallPerception::add_frame(const cv::Mat& image, hardware::CameraId camera, double head_pan,
                               double head_tilt) {
  auto percept = source_->detect(image, camera, head_pan, head_tilt);
  frame_percept_ = percept;
  if (!percept) return false;
  last_percept_ = percept;
  return filter_.update(*percept);
}

}  // namespace cdemo::behavior
