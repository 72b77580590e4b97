#pragma once

#include <vector>

#include "cdemo/sim/field.hpp"

namespace cdemo::sim {

enum class TeamColour { kPink, kBlue };

struct Defender {
  Vec2 position = Vec2::Zero();
  double heading = 3.14159265358979323846;  // facing the attacker by default
  TeamColour band = TeamColour::kBlue;
};

// Everything in the simulated world at one instant (ground truth).
struct WorldState {
  FieldGeometry field;
  RobotBody body;
  Pose2 attacker;
  TeamColour attacker_band = TeamColour::kPink;
  double head_pan = 0.0;   // radians, positive left
  double head_tilt = 0.0;  // radians, positive down
  Vec2 ball = Vec2::Zero();
  Vec2 ball_velocity = Vec2::Zero();
  std::vector<Defender> defenders;
  double time_s = 0.0;  // simulated seconds since the trial started
  // Where a referee puts the ball after a foul: the trial's initial ball position
  // (the paper's "replacement of the ball to the initial position").
  Vec2 ball_replacement = Vec2::Zero();
};

}  // namespace cdemo::sim
