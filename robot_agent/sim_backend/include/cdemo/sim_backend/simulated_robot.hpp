#pragma once

#include <opencv2/core.hpp>

#include "cdemo/hardware/robot_hardware.hpp"
#include "cdemo/sim/pose_estimator.hpp"
#include "cdemo/sim/simulator.hpp"
#include "cdemo/vision/perception.hpp"
#include "cdemo/vision/renderer.hpp"

namespace cdemo::sim_backend {

// The robot's hardware over the simulator: motion skills are the simulator's
// estimate-driven primitives (commands in the robot frame; the true ball only matters
// to the kick's physics), the cameras render the simulated world from the head's
// current angles, and localisation adds noise to the true pose. One per trial; not
// thread-safe.
class SimulatedRobot final : public hardware::Motion,
                             public hardware::Head,
                             public hardware::Camera,
                             public hardware::Localization,
                             public hardware::Referee {
 public:
  // `top` and `bottom` render the two cameras (each built on its camera's model).
  SimulatedRobot(sim::Simulator& simulator, vision::Renderer& top, vision::Renderer& bottom,
                 sim::PoseEstimator& pose_estimator);
  // Without cameras: capture() returns an empty image, for percept sources that model
  // the cameras instead of looking (robot_agent/model).
  SimulatedRobot(sim::Simulator& simulator, sim::PoseEstimator& pose_estimator);

  [[nodiscard]] hardware::RobotHardware hardware();

  hardware::SkillResult walk_to(const geometry::Pose2& target) override;
  hardware::SkillResult turn(double angle) override;
  hardware::SkillResult line_up(const geometry::Vec2& ball) override;
  hardware::SkillResult kick(hardware::KickKind kind, double bearing,
                             const geometry::Vec2& ball) override;
  hardware::SkillResult scan(const std::function<void(double, double)>& on_stop) override;
  hardware::SkillResult look(double pan, double tilt) override;
  const cv::Mat& capture(hardware::CameraId camera) override;
  geometry::Pose2 estimate_pose() override;
  [[nodiscard]] double elapsed_s() const override;
  [[nodiscard]] bool trial_over() const override;

  [[nodiscard]] int frames_rendered() const { return frames_; }
  [[nodiscard]] const sim::Simulator& simulator() const { return sim_; }

 private:
  hardware::SkillResult report(const sim::StepReport& step, int fouls_before,
                               const geometry::Pose2& odometry = {}) const;

  sim::Simulator& sim_;
  vision::Renderer* top_ = nullptr;
  vision::Renderer* bottom_ = nullptr;
  sim::PoseEstimator& pose_estimator_;
  cv::Mat image_;
  int frames_ = 0;
};

}  // namespace cdemo::sim_backend
