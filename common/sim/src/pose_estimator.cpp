#include "cdemo/sim/pose_estimator.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::sim {
namespace {

double wrapped(double angle) {
  double a = std::remainder(angle, 2.0 * std::numbers::pi);
  if (a < -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace

void PoseNoise::validate() const {
  core::require(std::isfinite(sigma_xy_m) && sigma_xy_m >= 0.0 && sigma_xy_m <= 2.0, "sigma_xy_m",
                "must be in [0, 2] metres, got " + std::to_string(sigma_xy_m));
  core::require(
      std::isfinite(sigma_heading_rad) && sigma_heading_rad >= 0.0 && sigma_heading_rad <= 1.0,
      "sigma_heading_rad", "must be in [0, 1] radians, got " + std::to_string(sigma_heading_rad));
}

PoseEstimator::PoseEstimator(PoseNoise noise, std::uint64_t seed) : noise_(noise), rng_(seed) {
  noise_.validate();
}

geometry::Pose2 PoseEstimator::estimate(const geometry::Pose2& truth) {
  if (!std::isfinite(truth.x) || !std::isfinite(truth.y) || !std::isfinite(truth.heading)) {
    throw std::invalid_argument("PoseEstimator::estimate: the true pose must be finite");
  }
  geometry::Pose2 e = truth;
  e.x += noise_.sigma_xy_m * normal_(rng_);
  e.y += noise_.sigma_xy_m * normal_(rng_);
  e.heading = wrapped(e.heading + noise_.sigma_heading_rad * normal_(rng_));
  return e;
}

}  // namespace cdemo::sim
