#pragma once

#include <Eigen/Core>
#include <optional>

#include "cdemo/geometry/field.hpp"
#include "cdemo/geometry/nao.hpp"

// The Nao v3 top camera as a pinhole model. Frames: the field frame of cdemo::geometry
// (x towards the opponent goal, y left, z up); the robot frame (origin on the ground
// below the neck, x forward, y left, z up); the optical frame (x right, y down, z
// forward). Pixel coordinates are continuous with (0, 0) at the top-left corner of the
// image, so the centre of pixel (column i, row j) is (i + 0.5, j + 0.5).
namespace cdemo::vision {

// Nao v3 head joint limits (Aldebaran documentation) for callers that plan head motion;
// the camera model itself accepts any finite angle so that tests can look anywhere.
inline constexpr double kHeadYawLimit = geometry::kNaoHeadYawLimit;    // radians, both sides
inline constexpr double kHeadPitchMin = geometry::kNaoHeadPitchMin;    // radians, up
inline constexpr double kHeadPitchMax = geometry::kNaoHeadPitchMax;    // radians, down

struct CameraConfig {
  int width = 640;
  int height = 480;
  double horizontal_fov_rad = 47.8 * 3.14159265358979323846 / 180.0;
  double vertical_fov_rad = 36.8 * 3.14159265358979323846 / 180.0;
  // Ground to the HeadYaw/HeadPitch joints with the robot standing in its walk posture
  // (rUNSWift 2010 assumes 0.44 m); the top of the head is then at about 0.58 m.
  double neck_height_m = 0.44;
  // Top camera in the head frame (Aldebaran: (0.0539, 0, 0.0679) m, pitch 0).
  double camera_x_m = 0.0539;
  double camera_y_m = 0.0;
  double camera_z_m = 0.0679;
  double camera_pitch_rad = 0.0;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

// The Nao v3 top camera is CameraConfig's default. The bottom camera looks 40 degrees
// further down from (0.0488, 0, 0.02381) m in the head frame (Aldebaran documentation); it
// sees the ball at the robot's feet, below the top camera's image.
[[nodiscard]] CameraConfig nao_top_camera();
[[nodiscard]] CameraConfig nao_bottom_camera();

// Where the camera is for one robot pose and head angle. Built by CameraModel::pose();
// the model assumes no roll, which the renderer and the detector rely on.
struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // optical centre, field frame
  Eigen::Matrix3d world_from_optical = Eigen::Matrix3d::Identity();
  double yaw = 0.0;       // bearing of the optical axis in the field frame (heading + pan)
  double pitch = 0.0;     // of the optical axis below the horizontal (tilt + mount pitch)
  geometry::Pose2 robot;  // the robot pose the camera pose was computed from
  double head_pan = 0.0;
  double head_tilt = 0.0;
};

class CameraModel {
 public:
  // Throws core::ConfigError when `config` is invalid.
  explicit CameraModel(CameraConfig config = {});

  [[nodiscard]] const CameraConfig& config() const { return config_; }
  [[nodiscard]] int width() const { return config_.width; }
  [[nodiscard]] int height() const { return config_.height; }
  [[nodiscard]] double fx() const { return fx_; }
  [[nodiscard]] double fy() const { return fy_; }
  [[nodiscard]] double cx() const { return cx_; }
  [[nodiscard]] double cy() const { return cy_; }

  // Throws std::invalid_argument for a non-finite pose or angle.
  [[nodiscard]] CameraPose pose(const geometry::Pose2& robot, double head_pan,
                                double head_tilt) const;
  // The same head angles with the robot at the origin: ground points then come out in
  // the robot frame. This is what perception uses, since it must not know the true pose.
  [[nodiscard]] CameraPose pose_in_robot_frame(double head_pan, double head_tilt) const;

  // Pixel of a field-frame point, or nullopt when it is behind the camera or outside
  // the image.
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const CameraPose& pose,
                                                       const Eigen::Vector3d& world) const;
  // As project() but also for points outside the image (still nullopt behind the
  // camera, closer than `min_depth_m` along the optical axis).
  [[nodiscard]] std::optional<Eigen::Vector2d> project_unbounded(const CameraPose& pose,
                                                                 const Eigen::Vector3d& world,
                                                                 double min_depth_m = 1e-3) const;
  // Unit ray through pixel (u, v), in the field frame.
  [[nodiscard]] Eigen::Vector3d pixel_ray(const CameraPose& pose, double u, double v) const;
  // Where the ray through (u, v) meets the ground (field frame, or robot frame for a
  // pose_in_robot_frame() pose); nullopt at or above the horizon.
  [[nodiscard]] std::optional<Eigen::Vector2d> pixel_to_ground(const CameraPose& pose, double u,
                                                               double v) const;
  // Image row (continuous v) of the horizon of the ground plane; below it (larger v)
  // pixels see the ground. May lie outside [0, height).
  [[nodiscard]] double horizon_row(const CameraPose& pose) const;

 private:
  CameraConfig config_;
  double fx_;
  double fy_;
  double cx_;
  double cy_;
};

// Field-frame point expressed in the frame of `robot` (x forward, y left).
[[nodiscard]] Eigen::Vector2d to_robot_frame(const geometry::Pose2& robot,
                                             const Eigen::Vector2d& world);
// Angle wrapped into [-pi, pi].
[[nodiscard]] double wrap_angle(double angle);

}  // namespace cdemo::vision
