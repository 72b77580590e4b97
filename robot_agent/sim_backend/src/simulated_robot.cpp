#include "cdemo/sim_backend/simulated_robot.hpp"

namespace cdemo::sim_backend {

SimulatedRobot::SimulatedRobot(sim::Simulator& simulator, vision::Renderer& renderer,
                               vision::PoseEstimator& pose_estimator)
    : sim_(simulator), renderer_(renderer), pose_estimator_(pose_estimator) {}

hardware::RobotHardware SimulatedRobot::hardware() {
  return hardware::RobotHardware{*this, *this, *this, *this, *this};
}

hardware::SkillResult SimulatedRobot::report(const sim::StepReport& step, int fouls_before) const {
  hardware::SkillResult result;
  result.duration_s = step.duration_s;
  result.trial_over = sim_.finished();
  // A foul puts the ball back at its start: it is no longer where the robot saw it.
  result.ball_lost = sim_.fouls() > fouls_before;
  result.foul = sim_.fouls() > fouls_before;
  return result;
}

hardware::SkillResult SimulatedRobot::search_ball() {
  const int fouls = sim_.fouls();
  return report(sim_.search_ball(), fouls);
}

hardware::SkillResult SimulatedRobot::approach_ball() {
  const int fouls = sim_.fouls();
  return report(sim_.approach_ball(), fouls);
}

hardware::SkillResult SimulatedRobot::line_up() {
  const int fouls = sim_.fouls();
  return report(sim_.line_up(), fouls);
}

hardware::SkillResult SimulatedRobot::kick(hardware::KickKind kind, double bearing) {
  const int fouls = sim_.fouls();
  const auto strength =
      kind == hardware::KickKind::kStrong ? sim::KickStrength::kStrong : sim::KickStrength::kWeak;
  const auto step = sim_.kick(strength, sim_.world().attacker.heading + bearing);
  auto result = report(step, fouls);
  result.ball_lost = true;  // the ball has left; the robot must find it again
  return result;
}

hardware::SkillResult SimulatedRobot::scan(const std::function<void(double, double)>& on_stop) {
  const int fouls = sim_.fouls();
  const auto step = sim_.scan_free_space([&](const sim::WorldState& world) {
    if (on_stop) on_stop(world.head_pan, world.head_tilt);
  });
  return report(step, fouls);
}

const cv::Mat& SimulatedRobot::capture() {
  renderer_.render(sim_.world(), image_);
  ++frames_;
  return image_;
}

sim::Pose2 SimulatedRobot::estimate_pose() {
  return pose_estimator_.estimate(sim_.world().attacker);
}

double SimulatedRobot::elapsed_s() const { return sim_.world().time_s; }

bool SimulatedRobot::trial_over() const { return sim_.finished(); }

}  // namespace cdemo::sim_backend
