#pragma once

#include <cstdint>
#include <random>

#include "cdemo/geometry/pose2.hpp"

// A stand-in for localisation: the true pose with Gaussian noise. It reads the true
// pose, so it belongs with the simulator, not in the robot-side vision library (issue
// 26: it was vision::PoseEstimator).
namespace cdemo::sim {

// Gaussian localisation error. The defaults (5 cm per axis, 2 degrees) are a plausible
// figure for a well-localised SPL robot near the centre of the field.
struct PoseNoise {
  double sigma_xy_m = 0.05;
  double sigma_heading_rad = 2.0 * 3.14159265358979323846 / 180.0;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

// Adds independent zero-mean Gaussian noise to x, y and heading (the heading wrapped into
// [-pi, pi]). Deterministic for a given seed and call sequence.
class PoseEstimator {
 public:
  PoseEstimator(PoseNoise noise, std::uint64_t seed);
  // Throws std::invalid_argument for a non-finite pose.
  [[nodiscard]] geometry::Pose2 estimate(const geometry::Pose2& truth);

 private:
  PoseNoise noise_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace cdemo::sim
