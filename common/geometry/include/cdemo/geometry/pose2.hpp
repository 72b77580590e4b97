#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

// Plane geometry in metres and radians. A frame has x forward, y to the left, angles
// counter-clockwise. The field frame has its origin at the centre spot and x towards the
// opponent goal; a robot frame has its origin on the ground below the robot's neck.
namespace cdemo::geometry {

using Vec2 = Eigen::Vector2d;

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;  // radians, counter-clockwise from +x

  [[nodiscard]] Vec2 position() const { return {x, y}; }
};

// An angle mapped into (-pi, pi].
[[nodiscard]] inline double normalize_angle(double angle) {
  double a = std::remainder(angle, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

[[nodiscard]] inline Vec2 unit_vector(double angle) { return {std::cos(angle), std::sin(angle)}; }

// `v` turned counter-clockwise by `angle`.
[[nodiscard]] inline Vec2 rotate(const Vec2& v, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// A point given in the parent frame, expressed in the frame of `pose`.
[[nodiscard]] inline Vec2 to_local(const Pose2& pose, const Vec2& parent) {
  return rotate(parent - pose.position(), -pose.heading);
}

// A point given in the frame of `pose`, expressed in the parent frame.
[[nodiscard]] inline Vec2 to_parent(const Pose2& pose, const Vec2& local) {
  return pose.position() + rotate(local, pose.heading);
}

// `b` given in the frame of `a`, expressed in a's parent frame (a then b).
[[nodiscard]] inline Pose2 compose(const Pose2& a, const Pose2& b) {
  const Vec2 p = to_parent(a, b.position());
  return {p.x(), p.y(), normalize_angle(a.heading + b.heading)};
}

// The pose `b` of the parent frame, expressed in the frame of `a`.
[[nodiscard]] inline Pose2 relative(const Pose2& a, const Pose2& b) {
  const Vec2 p = to_local(a, b.position());
  return {p.x(), p.y(), normalize_angle(b.heading - a.heading)};
}

}  // namespace cdemo::geometry
