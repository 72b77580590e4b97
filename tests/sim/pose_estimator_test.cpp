// sim::PoseEstimator: localisation's stand-in, the true pose with Gaussian noise (moved
// out of the robot-side vision library, issue 26).
#include "cdemo/sim/pose_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a < -kPi ? a + 2.0 * kPi : a;
}

using geometry::Pose2;

TEST(PoseEstimator, IsSeededAndHasTheConfiguredSpread) {
  PoseEstimator a({}, 11);
  PoseEstimator b({}, 11);
  PoseEstimator c({}, 12);
  const Pose2 truth{1.0, -0.5, 170.0 * kDeg};
  double sx = 0.0;
  double sxx = 0.0;
  double sh = 0.0;
  double shh = 0.0;
  bool differs = false;
  constexpr int kSamples = 4000;
  for (int i = 0; i < kSamples; ++i) {
    const Pose2 ea = a.estimate(truth);
    const Pose2 eb = b.estimate(truth);
    const Pose2 ec = c.estimate(truth);
    ASSERT_EQ(ea.x, eb.x);
    ASSERT_EQ(ea.heading, eb.heading);
    differs = differs || ea.x != ec.x;
    const double dx = ea.x - truth.x;
    const double dh = wrap_angle(ea.heading - truth.heading);
    EXPECT_LE(std::abs(ea.heading), kPi);
    sx += dx;
    sxx += dx * dx;
    sh += dh;
    shh += dh * dh;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sx / kSamples, 0.0, 0.005);
  EXPECT_NEAR(std::sqrt(sxx / kSamples), 0.05, 0.004);
  EXPECT_NEAR(sh / kSamples, 0.0, 0.003);
  EXPECT_NEAR(std::sqrt(shh / kSamples), 2.0 * kDeg, 0.15 * kDeg);
}

TEST(PoseEstimator, RejectsBadInput) {
  PoseNoise noise;
  noise.sigma_xy_m = -0.1;
  try {
    const PoseEstimator e(noise, 1);
    FAIL() << "accepted a negative sigma";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "sigma_xy_m");
  }
  PoseEstimator e({}, 1);
  EXPECT_THROW((void)e.estimate({NAN, 0.0, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::sim
