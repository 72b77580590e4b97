#pragma once

#include <functional>
#include <opencv2/core.hpp>

#include "cdemo/sim/field.hpp"

// What the behaviour needs of a robot's body. The simulated backend
// (robot_agent/sim_backend) implements these over the simulator and the renderer; a
// NaoQi backend would implement them over ALMotion, ALVideoDevice and localisation.
// Each skill blocks until it is done (real time on a Nao, simulated time here).
namespace cdemo::hardware {

enum class KickKind { kStrong, kWeak };  // shoot, dribble

struct SkillResult {
  double duration_s = 0.0;
  bool ball_lost = false;   // the ball is no longer where the robot believed it
  bool trial_over = false;  // the referee ended the trial (goal, out, timeout, ...)
  // The referee called a foul during this skill (the robot or the ball touched a
  // defender) and put the ball back. The behaviour tells its decision maker, so
  // that a choice that just fouled need not be repeated.
  bool foul = false;
};

class Motion {
 public:
  virtual ~Motion() = default;
  // Looks around (and turns) until the ball is in sight.
  virtual SkillResult search_ball() = 0;
  // Walks to the ball, ending behind it and facing it.
  virtual SkillResult approach_ball() = 0;
  // Fine alignment with the ball for a kick.
  virtual SkillResult line_up() = 0;
  // Kicks towards `bearing` (radians in the robot frame, 0 ahead, positive left).
  virtual SkillResult kick(KickKind kind, double bearing) = 0;
};

class Head {
 public:
  virtual ~Head() = default;
  // The free-space head pan: stops at several pan angles and calls `on_stop(pan,
  // tilt)` at each while the head is still, then returns to centre.
  virtual SkillResult scan(const std::function<void(double pan, double tilt)>& on_stop) = 0;
};

class Camera {
 public:
  virtual ~Camera() = default;
  // The current BGR image of the top camera; valid until the next call.
  virtual const cv::Mat& capture() = 0;
};

class Localization {
 public:
  virtual ~Localization() = default;
  // The robot's own estimate of its pose on the field (never ground truth).
  virtual sim::Pose2 estimate_pose() = 0;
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
