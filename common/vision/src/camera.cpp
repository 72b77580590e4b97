#include "cdemo/vision/camera.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::vision {
namespace {

using core::require;

Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0.0, std::sin(a), std::cos(a), 0.0, 0.0, 0.0, 1.0;
  return r;
}

// Positive angles turn +x towards -z, so a positive head pitch looks down as on the Nao.
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0.0, std::sin(a), 0.0, 1.0, 0.0, -std::sin(a), 0.0, std::cos(a);
  return r;
}

// Columns: the optical x (right), y (down) and z (forward) axes in a body frame with
// x forward, y left, z up.
Eigen::Matrix3d body_from_optical() {
  Eigen::Matrix3d m;
  m << 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0;
  return m;
}

}  // namespace

void CameraConfig::validate() const {
  require(width >= 16 && width <= 8192, "width",
          "must be in [16, 8192], got " + std::to_string(width));
  require(height >= 16 && height <= 8192, "height",
          "must be in [16, 8192], got " + std::to_string(height));
  require(
      std::isfinite(horizontal_fov_rad) && horizontal_fov_rad > 0.01 && horizontal_fov_rad < 3.0,
      "horizontal_fov_rad",
      "must be in (0.01, 3) radians, got " + std::to_string(horizontal_fov_rad));
  require(std::isfinite(vertical_fov_rad) && vertical_fov_rad > 0.01 && vertical_fov_rad < 3.0,
          "vertical_fov_rad",
          "must be in (0.01, 3) radians, got " + std::to_string(vertical_fov_rad));
  require(std::isfinite(neck_height_m) && neck_height_m > 0.05 && neck_height_m < 3.0,
          "neck_height_m", "must be in (0.05, 3) metres, got " + std::to_string(neck_height_m));
  require(std::isfinite(camera_x_m) && std::abs(camera_x_m) < 0.5, "camera_x_m",
          "must be finite and within 0.5 m of the neck");
  require(std::isfinite(camera_y_m) && std::abs(camera_y_m) < 0.5, "camera_y_m",
          "must be finite and within 0.5 m of the neck");
  require(std::isfinite(camera_z_m) && std::abs(camera_z_m) < 0.5, "camera_z_m",
          "must be finite and within 0.5 m of the neck");
  require(std::isfinite(camera_pitch_rad) && std::abs(camera_pitch_rad) < 1.5, "camera_pitch_rad",
          "must be in (-1.5, 1.5) radians, got " + std::to_string(camera_pitch_rad));
}

CameraConfig nao_top_camera() { return {}; }

CameraConfig nao_bottom_camera() {
  CameraConfig c;
  c.camera_x_m = 0.0488;
  c.camera_z_m = 0.02381;
  c.camera_pitch_rad = 40.0 * std::numbers::pi / 180.0;
  return c;
}

CameraModel::CameraModel(CameraConfig config) : config_(config) {
  config_.validate();
  fx_ = 0.5 * config_.width / std::tan(config_.horizontal_fov_rad / 2.0);
  fy_ = 0.5 * config_.height / std::tan(config_.vertical_fov_rad / 2.0);
  cx_ = 0.5 * config_.width;
  cy_ = 0.5 * config_.height;
}

CameraPose CameraModel::pose(const geometry::Pose2& robot, double head_pan,
                             double head_tilt) const {
  if (!std::isfinite(robot.x) || !std::isfinite(robot.y) || !std::isfinite(robot.heading)) {
    throw std::invalid_argument("CameraModel::pose: robot pose must be finite");
  }
  if (!std::isfinite(head_pan) || std::abs(head_pan) > std::numbers::pi) {
    throw std::invalid_argument(
        "CameraModel::pose: head_pan must be finite and within [-pi, pi], got " +
        std::to_string(head_pan));
  }
  if (!std::isfinite(head_tilt) || std::abs(head_tilt) >= std::numbers::pi / 2.0) {
    throw std::invalid_argument(
        "CameraModel::pose: head_tilt must be finite and within (-pi/2, pi/2), got " +
        std::to_string(head_tilt));
  }
  const Eigen::Matrix3d world_from_robot = rot_z(robot.heading);
  const Eigen::Matrix3d robot_from_head = rot_z(head_pan) * rot_y(head_tilt);
  const Eigen::Vector3d offset(config_.camera_x_m, config_.camera_y_m, config_.camera_z_m);
  CameraPose p;
  p.position = Eigen::Vector3d(robot.x, robot.y, 0.0) +
               world_from_robot *
                   (Eigen::Vector3d(0.0, 0.0, config_.neck_height_m) + robot_from_head * offset);
  p.yaw = wrap_angle(robot.heading + head_pan);
  p.pitch = head_tilt + config_.camera_pitch_rad;
  p.world_from_optical = rot_z(p.yaw) * rot_y(p.pitch) * body_from_optical();
  p.robot = robot;
  p.head_pan = head_pan;
  p.head_tilt = head_tilt;
  return p;
}

CameraPose CameraModel::pose_in_robot_frame(double head_pan, double head_tilt) const {
  return pose(geometry::Pose2{}, head_pan, head_tilt);
}

std::optional<Eigen::Vector2d> CameraModel::project_unbounded(const CameraPose& pose,
                                                              const Eigen::Vector3d& world,
                                                              double min_depth_m) const {
  const Eigen::Vector3d pc = pose.world_from_optical.transpose() * (world - pose.position);
  if (!(pc.z() >= min_depth_m)) return std::nullopt;
  return Eigen::Vector2d(fx_ * pc.x() / pc.z() + cx_, fy_ * pc.y() / pc.z() + cy_);
}

std::optional<Eigen::Vector2d> CameraModel::project(const CameraPose& pose,
                                                    const Eigen::Vector3d& world) const {
  auto pixel = project_unbounded(pose, world);
  if (!pixel) return std::nullopt;
  const double u = pixel->x();
  const double v = pixel->y();
  if (u < 0.0 || v < 0.0 || u >= config_.width || v >= config_.height) return std::nullopt;
  return pixel;
}

Eigen::Vector3d CameraModel::pixel_ray(const CameraPose& pose, double u, double v) const {
  const Eigen::Vector3d optical((u - cx_) / fx_, (v - cy_) / fy_, 1.0);
  return (pose.world_from_optical * optical).normalized();
}

std::optional<Eigen::Vector2d> CameraModel::pixel_to_ground(const CameraPose& pose, double u,
                                                            double v) const {
  const Eigen::Vector3d ray = pixel_ray(pose, u, v);
  // Rays within ~0.06 degrees of the horizon would meet the ground kilometres away.
  if (!(ray.z() < -1e-3) || !(pose.position.z() > 0.0)) return std::nullopt;
  const double t = -pose.position.z() / ray.z();
  return Eigen::Vector2d(pose.position.x() + t * ray.x(), pose.position.y() + t * ray.y());
}

double CameraModel::horizon_row(const CameraPose& pose) const {
  // With no roll the horizon is the row whose ray is horizontal: tan(pitch) = (v - cy) / fy
  // measured upwards.
  return cy_ - fy_ * std::tan(pose.pitch);
}

Eigen::Vector2d to_robot_frame(const geometry::Pose2& robot, const Eigen::Vector2d& world) {
  const double c = std::cos(robot.heading);
  const double s = std::sin(robot.heading);
  const double dx = world.x() - robot.x;
  const double dy = world.y() - robot.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

double wrap_angle(double angle) {
  if (!std::isfinite(angle)) return angle;
  double a = std::remainder(angle, 2.0 * std::numbers::pi);
  if (a < -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace cdemo::vision
