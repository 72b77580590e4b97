#include "cdemo/vision/ball_filter.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::vision {
namespace {

using core::require;

Eigen::Matrix2d rotation(double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return r;
}

}  // namespace

void BallFilterConfig::validate() const {
  require(std::isfinite(motion_xy_sd_m) && motion_xy_sd_m >= 0.0 && motion_xy_sd_m <= 1.0,
          "motion_xy_sd_m", "must be in [0, 1] metres, got " + std::to_string(motion_xy_sd_m));
  require(std::isfinite(motion_heading_sd_rad) && motion_heading_sd_rad >= 0.0 &&
              motion_heading_sd_rad <= 1.0,
          "motion_heading_sd_rad",
          "must be in [0, 1] radians, got " + std::to_string(motion_heading_sd_rad));
  require(std::isfinite(min_motion_m) && min_motion_m >= 0.0, "min_motion_m",
          "must be non-negative");
  require(std::isfinite(min_motion_rad) && min_motion_rad >= 0.0, "min_motion_rad",
          "must be non-negative");
  require(std::isfinite(gate_chi2) && gate_chi2 > 0.0, "gate_chi2",
          "must be positive, got " + std::to_string(gate_chi2));
  require(outliers_to_restart >= 1 && outliers_to_restart <= 100, "outliers_to_restart",
          "must be in [1, 100], got " + std::to_string(outliers_to_restart));
}

double BallEstimate::max_sd() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(covariance, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

double BallEstimate::bearing() const { return std::atan2(position.y(), position.x()); }

BallFilter::BallFilter(BallFilterConfig config) : config_(config) { config_.validate(); }

void BallFilter::reset() {
  estimate_.reset();
  outliers_ = 0;
}

void BallFilter::predict(const geometry::Pose2& odometry) {
  if (!estimate_) return;
  const Eigen::Matrix2d r = rotation(-odometry.heading);
  BallEstimate& e = *estimate_;
  e.position = geometry::to_local(odometry, e.position);
  e.covariance = r * e.covariance * r.transpose();
  const bool translated = odometry.position().norm() > config_.min_motion_m;
  const bool turned = std::abs(odometry.heading) > config_.min_motion_rad;
  if (translated) {
    e.covariance += config_.motion_xy_sd_m * config_.motion_xy_sd_m * Eigen::Matrix2d::Identity();
  }
  if (translated || turned) {
    // A heading error theta moves the ball by theta x range, across the line of sight.
    const Eigen::Vector2d across(-e.position.y(), e.position.x());
    const double s = config_.motion_heading_sd_rad;
    e.covariance += s * s * across * across.transpose();
  }
}

bool BallFilter::update(const BallPercept& percept) {
  if (!estimate_) {
    estimate_ = BallEstimate{percept.position, percept.covariance, 1};
    outliers_ = 0;
    return true;
  }
  BallEstimate& e = *estimate_;
  const Eigen::Vector2d innovation = percept.position - e.position;
  const Eigen::Matrix2d s = e.covariance + percept.covariance;
  const Eigen::Matrix2d s_inv = s.inverse();
  if (innovation.dot(s_inv * innovation) > config_.gate_chi2) {
    if (++outliers_ >= config_.outliers_to_restart) {
      estimate_ = BallEstimate{percept.position, percept.covariance, 1};
      outliers_ = 0;
    }
    return false;
  }
  outliers_ = 0;
  const Eigen::Matrix2d gain = e.covariance * s_inv;
  e.position += gain * innovation;
  // Joseph form keeps the covariance symmetric and positive.
  const Eigen::Matrix2d i_k = Eigen::Matrix2d::Identity() - gain;
  e.covariance =
      i_k * e.covariance * i_k.transpose() + gain * percept.covariance * gain.transpose();
  ++e.percepts;
  return true;
}

}  // namespace cdemo::vision
