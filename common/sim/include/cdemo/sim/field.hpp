#pragma once

#include "cdemo/geometry/field.hpp"
#include "cdemo/geometry/pose2.hpp"

// The field and plane geometry live in cdemo_geometry (robot-side code uses them without
// the simulator); these names keep the simulator's code and its users as they were.
namespace cdemo::sim {

using geometry::FieldGeometry;
using geometry::inside_field_lines;
using geometry::kBallRadius;
using geometry::normalize_angle;
using geometry::Pose2;
using geometry::RobotBody;
using geometry::unit_vector;
using geometry::Vec2;

}  // namespace cdemo::sim
