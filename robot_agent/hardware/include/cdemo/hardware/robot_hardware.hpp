#pragma once

#include <functional>
#include <opencv2/core.hpp>

#include "cdemo/geometry/pose2.hpp"

// What the behaviour needs of a robot's body. The simulated backend
// (robot_agent/sim_backend) implements these over the simulator and the renderer; a
// NaoQi backend would implement them over ALMotion, ALVideoDevice and localisation
// (docs/deployment.md). Each skill blocks until it is done (real time on a Nao, simulated
// time here). Everything is in the robot frame (x forward, y left, radians
// counter-clockwise): the body never tells the behaviour where the ball truly is.
namespace cdemo::hardware {

enum class KickKind { kStrong, kWeak };  // shoot, dribble
enum class CameraId { kTop, kBottom };   // the Nao's two head cameras

struct SkillResult {
  double duration_s = 0.0;
  bool ball_lost = false;   // the ball is no longer where the robot believed it
  bool trial_over = false;  // the referee ended the trial (goal, out, timeout, ...)
  // The referee called a foul during this skill (the robot or the ball touched a
  // defender) and put the ball back. The behaviour tells its decision maker, so
  // that a choice that just fouled need not be repeated.
  bool foul = false;
  // How the robot believes it moved: its pose at the end in the frame it started in
  // (odometry). The behaviour moves its ball belief by it.
  geometry::Pose2 odometry;
};

class Motion {
 public:
  virtual ~Motion() = default;
  // Walks to `target` in the robot's current frame (heading relative to the current
  // one), stepping around the obstacles the walk knows of.
  virtual SkillResult walk_to(const geometry::Pose2& target) = 0;
  // Turns on the spot by `angle` (positive left).
  virtual SkillResult turn(double angle) = 0;
  // Fine stepping, keeping the heading, until the ball believed at `ball` lies at the
  // kick engine's spot straight ahead.
  virtual SkillResult line_up(const geometry::Vec2& ball) = 0;
  // Kicks the ball believed at `ball` towards `bearing` (0 ahead, positive left), first
  // stepping around it to aim.
  virtual SkillResult kick(KickKind kind, double bearing, const geometry::Vec2& ball) = 0;
};

class Head {
 public:
  virtual ~Head() = default;
  // The free-space head pan: stops at several pan angles and calls `on_stop(pan,
  // tilt)` at each while the head is still, then returns to centre.
  virtual SkillResult scan(const std::function<void(double pan, double tilt)>& on_stop) = 0;
  // Turns the head to (pan, tilt) and waits until an image is sharp.
  virtual SkillResult look(double pan, double tilt) = 0;
};

class Camera {
 public:
  virtual ~Camera() = default;
  // The current BGR image of `camera` at the head's current angles; valid until the
  // next call.
  virtual const cv::Mat& capture(CameraId camera) = 0;
};

class Localization {
 public:
  virtual ~Localization() = default;
  // The robot's own estimate of its pose on the field (never ground truth).
  virtual geometry::Pose2 estimate_pose() = 0;
};

class Referee {
 public:
  virtual ~Referee() = default;
  // Seconds since the trial started, and whether it is over.
  [[nodiscard]] virtual double elapsed_s() const = 0;
  [[nodiscard]] virtual bool trial_over() const = 0;
};

struct RobotHardware {
  Motion& motion;
  Head& head;
  Camera& camera;
  Localization& localization;
  Referee& referee;
};

}  // namespace cdemo::hardware
