#pragma once

#include <cmath>

#include "cdemo/geometry/pose2.hpp"

// The RoboCup SPL 2010 field and the bodies on it, as plain data. Both the robot's
// perception (goal bearings from its pose estimate) and the simulator use these.
namespace cdemo::geometry {

// SPL 2010 dimensions. Lines are measured to their centres; docs/algorithms.md
// lists the sources.
struct FieldGeometry {
  double length = 6.0;  // between the goal lines
  double width = 4.0;   // between the side lines
  double line_width = 0.05;
  double carpet_border = 0.7;  // green carpet beyond the lines
  double goal_width = 1.4;     // inside the posts
  double goal_depth = 0.5;
  double goal_height = 0.8;
  double goal_post_radius = 0.05;
  double centre_circle_diameter = 1.25;
  double penalty_box_depth = 0.65;  // from the goal line into the field
  double penalty_box_width = 2.25;
  double penalty_mark_distance = 1.8;  // from the goal line
  double penalty_mark_size = 0.1;

  [[nodiscard]] double half_length() const { return length / 2.0; }
  [[nodiscard]] double half_width() const { return width / 2.0; }
  [[nodiscard]] Vec2 opponent_goal_centre() const { return {half_length(), 0.0}; }
  [[nodiscard]] Vec2 own_goal_centre() const { return {-half_length(), 0.0}; }
  // Centre of the left (y > 0) opponent goal post, and the right one.
  [[nodiscard]] Vec2 opponent_left_post() const { return {half_length(), goal_width / 2.0}; }
  [[nodiscard]] Vec2 opponent_right_post() const { return {half_length(), -goal_width / 2.0}; }
  [[nodiscard]] Vec2 opponent_penalty_mark() const {
    return {half_length() - penalty_mark_distance, 0.0};
  }
};

// A Nao seen from above and from the side.
struct RobotBody {
  double radius = 0.15;  // collision footprint
  double height = 0.58;
  double body_width = 0.28;
  double waist_band_height = 0.08;  // coloured band around the waist
  double waist_band_z = 0.30;       // bottom of the band above the ground
};

// SPL 2010 ball: an orange street-hockey ball, 56 mm across.
inline constexpr double kBallRadius = 0.028;

// True when `point` lies on or inside the field lines (the lines belong to the field).
[[nodiscard]] inline bool inside_field_lines(const FieldGeometry& field, const Vec2& point) {
  return std::abs(point.x()) <= field.half_length() + field.line_width / 2.0 &&
         std::abs(point.y()) <= field.half_width() + field.line_width / 2.0;
}

}  // namespace cdemo::geometry
