#pragma once

#include <opencv2/core.hpp>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/sim/field.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/free_space_detector.hpp"

namespace cdemo::behavior {

// Builds the observed state Z from the images of one head pan (visual sonar) and the
// robot's estimated pose (goal flags, goal bearing and range). Inputs: images with
// their head angles, an estimated pose. Output: a validated core::ObservedState.
class FreeSpacePerception {
 public:
  FreeSpacePerception(const vision::CameraModel& camera, const core::DecisionConfig& decision,
                      const sim::FieldGeometry& field = {},
                      const vision::FreeSpaceConfig& config = {});

  void begin();
  void add_frame(const cv::Mat& image, double head_pan, double head_tilt);
  // Throws std::logic_error if the result fails validation (a bug, not bad input).
  [[nodiscard]] core::ObservedState finish(const sim::Pose2& estimated_pose, std::uint32_t robot_id,
                                           std::int64_t time_ns) const;
  [[nodiscard]] int frame_count() const { return accumulator_.frame_count(); }

 private:
  vision::CameraModel camera_;
  core::DecisionConfig decision_;
  sim::FieldGeometry field_;
  vision::FreeSpaceAccumulator accumulator_;
};

}  // namespace cdemo::behavior
