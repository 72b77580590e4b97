#include "cdemo/vision/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::vision {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(CameraModel, IntrinsicsFollowTheNaoFieldOfView) {
  const CameraModel camera;
  EXPECT_EQ(camera.width(), 640);
  EXPECT_EQ(camera.height(), 480);
  EXPECT_NEAR(camera.fx(), 320.0 / std::tan(23.9 * kDeg), 1e-9);
  EXPECT_NEAR(camera.fy(), 240.0 / std::tan(18.4 * kDeg), 1e-9);
  // Nearly square pixels, about 722 px focal length.
  EXPECT_NEAR(camera.fx(), 722.2, 0.5);
  EXPECT_NEAR(camera.fy(), 721.4, 0.5);
  // 58 degrees diagonal.
  const double diagonal = 2.0 * std::atan(std::hypot(320.0 / camera.fx(), 240.0 / camera.fy()));
  EXPECT_NEAR(diagonal / kDeg, 57.2, 1.0);
}

TEST(CameraModel, RejectsInvalidConfigNamingTheKey) {
  CameraConfig config;
  config.width = 0;
  try {
    const CameraModel camera(config);
    FAIL() << "accepted width 0";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "width");
  }
  config = {};
  config.horizontal_fov_rad = std::nan("");
  EXPECT_THROW(CameraModel{config}, core::ConfigError);
  config = {};
  config.neck_height_m = -1.0;
  EXPECT_THROW(CameraModel{config}, core::ConfigError);
}

TEST(CameraModel, RejectsNonFinitePoseAndAngles) {
  const CameraModel camera;
  EXPECT_THROW((void)camera.pose({std::nan(""), 0.0, 0.0}, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW((void)camera.pose({}, INFINITY, 0.0), std::invalid_argument);
  EXPECT_THROW((void)camera.pose({}, 0.0, 1.6), std::invalid_argument);
}

TEST(CameraModel, CameraSitsOnTheHeadAtTheDocumentedHeight) {
  const CameraModel camera;
  const CameraPose level = camera.pose({1.0, 2.0, 0.0}, 0.0, 0.0);
  EXPECT_NEAR(level.position.x(), 1.0539, 1e-12);
  EXPECT_NEAR(level.position.y(), 2.0, 1e-12);
  EXPECT_NEAR(level.position.z(), 0.44 + 0.0679, 1e-12);
  // Panning left by 90 degrees on a robot facing +y puts the camera at -x of the neck.
  const CameraPose panned = camera.pose({0.0, 0.0, 90.0 * kDeg}, 90.0 * kDeg, 0.0);
  EXPECT_NEAR(panned.position.x(), -0.0539, 1e-12);
  EXPECT_NEAR(panned.position.y(), 0.0, 1e-12);
  EXPECT_NEAR(panned.yaw, 180.0 * kDeg, 1e-12);
}

TEST(CameraModel, OpticalAxisLooksAlongThePanAndDownTheTilt) {
  const CameraModel camera;
  const CameraPose pose = camera.pose({0.0, 0.0, 0.0}, 30.0 * kDeg, 20.0 * kDeg);
  // The image centre ray.
  const Eigen::Vector3d ray = camera.pixel_ray(pose, 320.0, 240.0);
  EXPECT_NEAR(std::atan2(ray.y(), ray.x()), 30.0 * kDeg, 1e-9);
  EXPECT_NEAR(std::asin(-ray.z()), 20.0 * kDeg, 1e-9);
  // Right of the image is to the right of the robot (smaller bearing), top is up.
  const Eigen::Vector3d right = camera.pixel_ray(pose, 600.0, 240.0);
  EXPECT_LT(std::atan2(right.y(), right.x()), 30.0 * kDeg);
  const Eigen::Vector3d top = camera.pixel_ray(pose, 320.0, 10.0);
  EXPECT_GT(top.z(), ray.z());
}

// Ground point -> pixel -> ground point for points 0.5 to 4 m ahead.
TEST(CameraModel, GroundRoundTripWithinOneCentimetre) {
  const CameraModel camera;
  int checked = 0;
  for (double pan : {-60.0, -20.0, 0.0, 25.0, 70.0}) {
    for (double tilt : {0.0, 10.0, 20.0, 29.0}) {
      const geometry::Pose2 robot{0.3, -0.4, 15.0 * kDeg};
      const CameraPose pose = camera.pose(robot, pan * kDeg, tilt * kDeg);
      for (double along = 0.5; along <= 4.0; along += 0.25) {
        for (double side : {-0.3, 0.0, 0.3}) {
          // A point `along` metres in the direction the head looks, `side` to its left.
          const double yaw = robot.heading + pan * kDeg;
          const Eigen::Vector2d ground = robot.position() +
                                         along * Eigen::Vector2d(std::cos(yaw), std::sin(yaw)) +
                                         side * Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
          const auto pixel = camera.project(pose, {ground.x(), ground.y(), 0.0});
          if (!pixel) continue;  // outside this view
          const auto back = camera.pixel_to_ground(pose, pixel->x(), pixel->y());
          ASSERT_TRUE(back.has_value()) << "pan " << pan << " tilt " << tilt << " at " << along;
          EXPECT_LT((*back - ground).norm(), 0.01);
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(CameraModel, PointsBehindOrAboveTheHorizonGiveNothing) {
  const CameraModel camera;
  const CameraPose pose = camera.pose({0.0, 0.0, 0.0}, 0.0, 10.0 * kDeg);
  EXPECT_FALSE(camera.project(pose, {-1.0, 0.0, 0.0}).has_value());  // behind
  EXPECT_FALSE(camera.project(pose, {0.0, 0.0, 0.5}).has_value());   // beside the lens
  EXPECT_FALSE(camera.project(pose, {1.0, 3.0, 0.0}).has_value());   // outside the view
  EXPECT_FALSE(camera.project_unbounded(pose, {-1.0, 0.0, 0.0}).has_value());
  EXPECT_TRUE(camera.project_unbounded(pose, {1.0, 3.0, 0.0}).has_value());
  const double horizon = camera.horizon_row(pose);
  EXPECT_NEAR(horizon, 240.0 - camera.fy() * std::tan(10.0 * kDeg), 1e-9);
  EXPECT_FALSE(camera.pixel_to_ground(pose, 320.0, horizon - 1.0).has_value());
  EXPECT_FALSE(camera.pixel_to_ground(pose, 100.0, 0.0).has_value());
  EXPECT_TRUE(camera.pixel_to_ground(pose, 320.0, horizon + 5.0).has_value());
  // A far point on the ground projects just below the horizon.
  const auto far = camera.project(pose, {200.0, 0.0, 0.0});
  ASSERT_TRUE(far.has_value());
  EXPECT_NEAR(far->y(), horizon, 2.0);
}

TEST(CameraModel, RobotFrameHelpers) {
  const geometry::Pose2 robot{1.0, 1.0, 90.0 * kDeg};
  const Eigen::Vector2d local = to_robot_frame(robot, {1.0, 3.0});
  EXPECT_NEAR(local.x(), 2.0, 1e-12);
  EXPECT_NEAR(local.y(), 0.0, 1e-12);
  EXPECT_NEAR(wrap_angle(3.5 * 3.14159265358979323846), -0.5 * 3.14159265358979323846, 1e-12);
  // A robot-frame pose gives robot-frame ground points.
  const CameraModel camera;
  const CameraPose in_robot = camera.pose_in_robot_frame(0.4, 0.3);
  const CameraPose on_field = camera.pose(robot, 0.4, 0.3);
  const auto a = camera.pixel_to_ground(in_robot, 300.0, 400.0);
  const auto b = camera.pixel_to_ground(on_field, 300.0, 400.0);
  ASSERT_TRUE(a && b);
  EXPECT_LT((*a - to_robot_frame(robot, *b)).norm(), 1e-9);
}

}  // namespace
}  // namespace cdemo::vision
