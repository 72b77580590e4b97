#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cdemo/geometry/pose2.hpp"
#include "cdemo/hardware/robot_hardware.hpp"
#include "cdemo/vision/ball_filter.hpp"

// What one FSM step did, as the robot knows it: the representation behind
// `robot_agent --trace` (docs/formats.md, "Trace") and the stuck monitor. Robot-side:
// it holds no ground truth; the runner adds the truth when it writes a line.
namespace cdemo::behavior {

// One camera image looked at for the ball.
struct BallSighting {
  hardware::CameraId camera = hardware::CameraId::kTop;
  double pan = 0.0;
  double tilt = 0.0;
  bool seen = false;     // the detector returned a percept
  bool fused = false;    // the filter took it
  bool clipped = false;  // the percept's outline was cut by the image edge or an obstacle
  double distance = 0.0;
  double bearing = 0.0;
};

struct StepTrace {
  std::uint32_t trial = 0;
  int step = 0;
  double start_s = 0.0;
  double end_s = 0.0;
  std::string state;  // FsmState names (to_string)
  std::string next_state;
  std::string transition;   // why: "ball found", "ball far from the line-up spot", ...
  std::string action;       // what the body did: "walk to (x, y, h)", "turn 3.14 rad", ...
  std::string search_rung;  // kSearchBall: where on the search ladder this sweep was
  double head_pan = 0.0;    // the head at the end of the step
  double head_tilt = 0.0;
  std::vector<BallSighting> sightings;
  std::optional<vision::BallEstimate> ball;      // the belief after the step
  std::optional<geometry::Vec2> search_hint;     // where the search believes the ball is
  std::optional<geometry::Pose2> pose_estimate;  // when the step read localisation
  // A decision taken in this step.
  bool decided = false;
  std::string decision_point;   // "action" | "dribble_direction"
  std::string choice;           // "shoot" | "dribble" | "slot N"
  std::string decision_source;  // "hand-coded", "correction", "teacher", "deadline"
  std::string decision_reason;
  bool kicked = false;
  std::string kick;  // "strong 0.12 rad" | "weak -0.50 rad"
  bool foul = false;
};

}  // namespace cdemo::behavior
