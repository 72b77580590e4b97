#pragma once

#include <Eigen/Core>
#include <optional>

#include "cdemo/geometry/pose2.hpp"
#include "cdemo/vision/ball_detector.hpp"

// The robot's belief about the ball over frames: a Kalman filter on the ball's position
// in the robot frame. The ball is modelled at rest (it moves only when kicked or put
// back by the referee, and then the behaviour starts the filter afresh); the robot's own
// motion moves the belief by odometry and widens it by the walk's error.
namespace cdemo::vision {

struct BallFilterConfig {
  // Error added per motion that translates the robot (any distance): the walk's final
  // position error per axis (SimConfig walk.position_noise is 0.02 m).
  double motion_xy_sd_m = 0.02;
  // Heading error per motion that moves or turns the robot (walk.heading_noise is
  // 0.05 rad): the ball's belief swings across by heading error x range.
  double motion_heading_sd_rad = 0.05;
  // Odometry smaller than this (head motions) adds no error.
  double min_motion_m = 1e-3;
  double min_motion_rad = 1e-3;
  // A percept farther than this Mahalanobis distance squared from the belief (with both
  // covariances) is an outlier; 13.8 holds 99.9 % of a 2-D Gaussian.
  double gate_chi2 = 13.8;
  // This many outliers in a row restart the filter at the latest percept: the ball is
  // no longer where it was believed (e.g. pushed by the referee).
  int outliers_to_restart = 2;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

struct BallEstimate {
  geometry::Vec2 position = geometry::Vec2::Zero();  // robot frame
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();
  int percepts = 0;  // fused since the filter (re)started

  // Standard deviation along the belief's widest axis.
  [[nodiscard]] double max_sd() const;
  [[nodiscard]] double distance() const { return position.norm(); }
  [[nodiscard]] double bearing() const;
};

class BallFilter {
 public:
  // Throws core::ConfigError for an invalid config.
  explicit BallFilter(BallFilterConfig config = {});

  // Forgets the ball.
  void reset();
  // The robot moved by `odometry` (its new pose in the frame it started in).
  void predict(const geometry::Pose2& odometry);
  // Fuses one percept (robot frame). Returns false when it was rejected as an outlier.
  bool update(const BallPercept& percept);

  [[nodiscard]] const std::optional<BallEstimate>& estimate() const { return estimate_; }
  [[nodiscard]] const BallFilterConfig& config() const { return config_; }

 private:
  BallFilterConfig config_;
  std::optional<BallEstimate> estimate_;
  int outliers_ = 0;
};

}  // namespace cdemo::vision
