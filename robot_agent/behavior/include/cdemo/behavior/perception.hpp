#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/geometry/field.hpp"
#include "cdemo/hardware/robot_hardware.hpp"
#include "cdemo/vision/ball_detector.hpp"
#include "cdemo/vision/ball_filter.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/free_space_detector.hpp"

namespace cdemo::behavior {

// Where the free-space ranges of one head pan come from. On the robot: the top camera's
// images through the visual sonar (VisionFreeSpace). A teacher's rollouts put a model of
// that pipeline's errors in its place (robot_agent/model), so that the same FSM plays
// the robot without rendering.
class FreeSpaceSource {
 public:
  virtual ~FreeSpaceSource() = default;
  virtual void begin() = 0;
  virtual void add_frame(const cv::Mat& image, double head_pan, double head_tilt) = 0;
  // Slot distances of the pan so far (slot 0 the rightmost), resized to the fan.
  virtual void finish(std::vector<float>& slot_dist) const = 0;
  [[nodiscard]] virtual int frame_count() const = 0;
};

// The visual sonar over the top camera's images (vision::FreeSpaceAccumulator).
class VisionFreeSpace final : public FreeSpaceSource {
 public:
  VisionFreeSpace(const vision::CameraModel& camera, const core::DecisionConfig& decision,
                  const vision::FreeSpaceConfig& config = {});
  void begin() override { accumulator_.begin(); }
  void add_frame(const cv::Mat& image, double head_pan, double head_tilt) override;
  void finish(std::vector<float>& slot_dist) const override { accumulator_.finish(slot_dist); }
  [[nodiscard]] int frame_count() const override { return accumulator_.frame_count(); }

 private:
  vision::CameraModel camera_;
  vision::FreeSpaceAccumulator accumulator_;
};

// Where ball percepts come from: each camera's image through the ball detector on the
// robot (VisionBallPercepts), a model of the detector's errors in a teacher's rollouts.
class BallPerceptSource {
 public:
  virtual ~BallPerceptSource() = default;
  // The percept in `image` of `camera` at the head's angles, robot frame; none if unseen.
  [[nodiscard]] virtual std::optional<vision::BallPercept> detect(const cv::Mat& image,
                                                                  hardware::CameraId camera,
                                                                  double head_pan,
                                                                  double head_tilt) = 0;
};

// The ball detector on both cameras' images.
class VisionBallPercepts final : public BallPerceptSource {
 public:
  VisionBallPercepts(const vision::CameraModel& top, const vision::CameraModel& bottom,
                     const vision::BallDetectorConfig& detector = {});
  [[nodiscard]] std::optional<vision::BallPercept> detect(const cv::Mat& image,
                                                          hardware::CameraId camera,
                                                          double head_pan,
                                                          double head_tilt) override;

 private:
  vision::BallDetector top_;
  vision::BallDetector bottom_;
};

// Builds the observed state Z from the images of one head pan (visual sonar) and the
// robot's estimated pose (goal flags, goal bearing and range). Inputs: images with
// their head angles, an estimated pose. Output: a validated core::ObservedState.
class FreeSpacePerception {
 public:
  FreeSpacePerception(const vision::CameraModel& camera, const core::DecisionConfig& decision,
                      const geometry::FieldGeometry& field = {},
                      const vision::FreeSpaceConfig& config = {});
  // The same over another source of slot ranges (e.g. a model of the visual sonar).
  FreeSpacePerception(std::unique_ptr<FreeSpaceSource> source, const core::DecisionConfig& decision,
                      const geometry::FieldGeometry& field = {});

  void begin() { source_->begin(); }
  void add_frame(const cv::Mat& image, double head_pan, double head_tilt) {
    source_->add_frame(image, head_pan, head_tilt);
  }
  // Throws std::logic_error if the result fails validation (a bug, not bad input).
  [[nodiscard]] core::ObservedState finish(const geometry::Pose2& estimated_pose,
                                           std::uint32_t robot_id, std::int64_t time_ns) const;
  [[nodiscard]] int frame_count() const { return source_->frame_count(); }

 private:
  std::unique_ptr<FreeSpaceSource> source_;
  core::DecisionConfig decision_;
  geometry::FieldGeometry field_;
  core::SlotFan fan_;
};

// The robot's ball belief from its two cameras: each image goes through the ball
// detector (robot-frame camera pose from the head angles), percepts are fused by the
// ball filter, and the robot's odometry carries the belief while it moves.
class BallPerception {
 public:
  BallPerception(const vision::CameraModel& top, const vision::CameraModel& bottom,
                 const vision::BallDetectorConfig& detector = {},
                 const vision::BallFilterConfig& filter = {});
  // The same filter over another source of percepts (e.g. a model of the detector).
  explicit BallPerception(std::unique_ptr<BallPerceptSource> source,
                          const vision::BallFilterConfig& filter = {});

  // Forgets the ball (it was kicked, or put back by the referee).
  void reset() { filter_.reset(); }
  void moved(const geometry::Pose2& odometry) { filter_.predict(odometry); }
  // Starts the belief afresh at the latest percept (seen, but not where believed).
  // False when there is none.
  bool restart_at_last_percept();
  // Looks for the ball in one image; true when a percept was fused.
  bool add_frame(const cv::Mat& image, hardware::CameraId camera, double head_pan,
                 double head_tilt);
  [[nodiscard]] const std::optional<vision::BallEstimate>& estimate() const {
    return filter_.estimate();
  }
  void forget_percept() { last_percept_.reset(); }
  // The latest percept since forget_percept(), fused or not.
  [[nodiscard]] const std::optional<vision::BallPercept>& last_percept() const {
    return last_percept_;
  }
  // The percept of the latest add_frame() alone (none when that image showed no ball).
  [[nodiscard]] const std::optional<vision::BallPercept>& camera_percept() const {
    return frame_percept_;
  }

 private:
  std::unique_ptr<BallPerceptSource> source_;
  vision::BallFilter filter_;
  std::optional<vision::BallPercept> last_percept_;
  std::optional<vision::BallPercept> frame_percept_;
};

}  // namespace cdemo::behavior
