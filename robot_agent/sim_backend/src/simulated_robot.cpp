#include "cdemo/sim_backend/simulated_robot.hpp"

namespace cdemo::sim_backend {

SimulatedRobot::SimulatedRobot(sim::Simulator& simulator, vision::Renderer& top,
                               vision::Renderer& bottom, sim::PoseEstimator& pose_estimator)
    : sim_(simulator), top_(&top), bottom_(&bottom), pose_estimator_(pose_estimator) {}

SimulatedRobot::SimulatedRobot(sim::Simulator& simulator, sim::PoseEstimator& pose_estimator)
    : sim_(simulator), pose_estimator_(pose_estimator) {}

hardware::RobotHardware SimulatedRobot::hardware() {
  return hardware::RobotHardware{*this, *this, *this, *this, *this};
}

hardware::SkillResult SimulatedRobot::report(const sim::StepReport& step, int fouls_before,
                                             const geometry::Pose2& odometry) const {
  hardware::SkillResult result;
  result.duration_s = step.duration_s;
  result.trial_over = sim_.finished();
  // A foul puts the ball back at its start: it is no longer where the robot saw it.
  result.ball_lost = sim_.fouls() > fouls_before;
  result.foul = sim_.fouls() > fouls_before;
  // The robot believes it did what it was told; the walk's error is the simulator's.
  result.odometry = odometry;
  return result;
}

hardware::SkillResult SimulatedRobot::walk_to(const geometry::Pose2& target) {
  const int fouls = sim_.fouls();
  return report(sim_.walk_relative(target), fouls, target);
}

hardware::SkillResult SimulatedRobot::turn(double angle) {
  const int fouls = sim_.fouls();
  return report(sim_.turn_in_place(angle), fouls, geometry::Pose2{0.0, 0.0, angle});
}

hardware::SkillResult SimulatedRobot::line_up(const geometry::Vec2& ball) {
  const int fouls = sim_.fouls();
  const double behind = sim_.config().approach.behind_distance;
  return report(sim_.line_up_to(ball), fouls, geometry::Pose2{ball.x() - behind, ball.y(), 0.0});
}

hardware::SkillResult SimulatedRobot::kick(hardware::KickKind kind, double bearing,
                                           const geometry::Vec2& ball) {
  const int fouls = sim_.fouls();
  const auto strength =
      kind == hardware::KickKind::kStrong ? sim::KickStrength::kStrong : sim::KickStrength::kWeak;
  const auto step = sim_.kick_believed(strength, bearing, ball);
  auto result = report(step, fouls);
  result.ball_lost = true;  // the ball has left (or the foot missed it); find it again
  return result;
}

hardware::SkillResult SimulatedRobot::scan(const std::function<void(double, double)>& on_stop) {
  const int fouls = sim_.fouls();
  const auto step = sim_.scan_free_space([&](const sim::WorldState& world) {
    if (on_stop) on_stop(world.head_pan, world.head_tilt);
  });
  return report(step, fouls);
}

hardware::SkillResult SimulatedRobot::look(double pan, double tilt) {
  const int fouls = sim_.fouls();
  return report(sim_.look(pan, tilt), fouls);
}

const cv::Mat& SimulatedRobot::capture(hardware::CameraId camera) {
  vision::Renderer* renderer = camera == hardware::CameraId::kTop ? top_ : bottom_;
  if (renderer == nullptr) {
    image_.release();
    return image_;
  }
  renderer->render(sim_.world(), image_);
  ++frames_;
  return image_;
}

geometry::Pose2 SimulatedRobot::estimate_pose() {
  return pose_estimator_.estimate(sim_.world().attacker);
}

double SimulatedRobot::elapsed_s() const { return sim_.world().time_s; }

bool SimulatedRobot::trial_over() const { return sim_.finished(); }

}  // namespace cdemo::sim_backend
