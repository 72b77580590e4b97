#pragma once

#include <opencv2/core.hpp>

#include "cdemo/hardware/robot_hardware.hpp"
#include "cdemo/sim/simulator.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/perception.hpp"
#include "cdemo/vision/renderer.hpp"

namespace cdemo::sim_backend {

// The robot's hardware over the simulator: motion skills advance simulated time, the
// camera renders the simulated world from the head's current angles, and
// localisation adds noise to the true pose. One per trial; not thread-safe.
class SimulatedRobot final : public hardware::Motion,
                             public hardware::Head,
                             public hardware::Camera,
                             public hardware::Localization,
                             public hardware::Referee {
 public:
  SimulatedRobot(sim::Simulator& simulator, vision::Renderer& renderer,
                 vision::PoseEstimator& pose_estimator);

  [[nodiscard]] hardware::RobotHardware hardware();

  hardware::SkillResult search_ball() override;
  hardware::SkillResult approach_ball() override;
  hardware::SkillResult line_up() override;
  hardware::SkillResult kick(hardware::KickKind kind, double bearing) override;
  hardware::SkillResult scan(const std::function<void(double, double)>& on_stop) override;
  const cv::Mat& capture() override;
  sim::Pose2 estimate_pose() override;
  [[nodiscard]] double elapsed_s() const override;
  [[nodiscard]] bool trial_over() const override;

  [[nodiscard]] int frames_rendered() const { return frames_; }
  [[nodiscard]] const sim::Simulator& simulator() const { return sim_; }

 private:
  hardware::SkillResult report(const sim::StepReport& step, int fouls_before) const;

  sim::Simulator& sim_;
  vision::Renderer& renderer_;
  vision::PoseEstimator& pose_estimator_;
  cv::Mat image_;
  int frames_ = 0;
};

}  // namespace cdemo::sim_backend
