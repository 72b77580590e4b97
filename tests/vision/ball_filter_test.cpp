#include "cdemo/vision/ball_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdemo/core/decision_config.hpp"

namespace cdemo::vision {
namespace {

BallPercept percept_at(const geometry::Vec2& position, double sd) {
  BallPercept p;
  p.position = position;
  p.covariance = sd * sd * Eigen::Matrix2d::Identity();
  return p;
}

TEST(BallFilter, ConvergesOnNoisyPerceptsAsOneOverN) {
  BallFilter filter;
  const geometry::Vec2 truth(1.5, -0.3);
  const double sd = 0.05;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, sd);
  double first_error = 0.0;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(filter.update(percept_at(truth + geometry::Vec2(noise(rng), noise(rng)), sd)));
    if (i == 0) first_error = (filter.estimate()->position - truth).norm();
  }
  const auto& e = *filter.estimate();
  EXPECT_EQ(e.percepts, 100);
  // The variance of a mean of 100: sd^2 / 100 per axis.
  EXPECT_NEAR(e.covariance(0, 0), sd * sd / 100.0, 1e-6);
  EXPECT_NEAR(e.max_sd(), sd / 10.0, 1e-4);
  EXPECT_LT((e.position - truth).norm(), 3.0 * sd / 10.0 * std::sqrt(2.0));
  EXPECT_LT((e.position - truth).norm(), first_error + 1e-9);
}

TEST(BallFilter, OdometryMovesTheBeliefAndWidensIt) {
  BallFilter filter;
  // Uncertain in range (x), sure in bearing (y), as a percept is.
  BallPercept percept = percept_at({1.0, 0.0}, 0.01);
  percept.covariance(0, 0) = 0.05 * 0.05;
  ASSERT_TRUE(filter.update(percept));
  // Walk 0.5 m forward and turn left by 90 degrees: the ball is 0.5 m to the right.
  filter.predict(geometry::Pose2{0.5, 0.0, std::numbers::pi / 2.0});
  const auto& e = *filter.estimate();
  EXPECT_NEAR(e.position.x(), 0.0, 1e-9);
  EXPECT_NEAR(e.position.y(), -0.5, 1e-9);
  const double xy = filter.config().motion_xy_sd_m;
  const double heading = filter.config().motion_heading_sd_rad;
  // The range uncertainty turned with the robot: it lies along y now. Across the line
  // of sight (now x): the bearing's, the walk error and heading error x range.
  EXPECT_NEAR(e.covariance(0, 0), 1e-4 + xy * xy + heading * heading * 0.25, 1e-9);
  EXPECT_NEAR(e.covariance(1, 1), 0.05 * 0.05 + xy * xy, 1e-9);
  EXPECT_NEAR(e.covariance(0, 1), 0.0, 1e-12);
  // Turning in place by 45 degrees turns the belief the other way round the robot.
  BallFilter turning;
  ASSERT_TRUE(turning.update(percept));
  const double q = std::numbers::pi / 4.0;
  turning.predict(geometry::Pose2{0.0, 0.0, q});
  const auto& t = *turning.estimate();
  EXPECT_NEAR(t.position.x(), std::cos(q), 1e-9);
  EXPECT_NEAR(t.position.y(), -std::sin(q), 1e-9);
  // R(-q) diag(a, b) R(-q)^T has off-diagonal -(a - b) sin q cos q; the heading error
  // adds s^2 x_across y_across with across = (-y, x).
  const double off = -(0.05 * 0.05 - 1e-4) * std::sin(q) * std::cos(q) +
                     heading * heading * std::sin(q) * std::cos(q);
  EXPECT_NEAR(t.covariance(0, 1), off, 1e-9);
  // A head motion adds nothing.
  const Eigen::Matrix2d before = e.covariance;
  filter.predict(geometry::Pose2{});
  EXPECT_TRUE(filter.estimate()->covariance.isApprox(before));
}

TEST(BallFilter, GatesOutliersAndRestartsWhenTheBallHasMoved) {
  BallFilter filter;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(filter.update(percept_at({1.0, 0.0}, 0.02)));
  // One wild percept is refused and changes nothing.
  EXPECT_FALSE(filter.update(percept_at({2.0, 1.0}, 0.02)));
  EXPECT_NEAR(filter.estimate()->position.x(), 1.0, 1e-9);
  // A consistent percept clears the outlier count.
  EXPECT_TRUE(filter.update(percept_at({1.01, 0.0}, 0.02)));
  EXPECT_FALSE(filter.update(percept_at({2.0, 1.0}, 0.02)));
  // The second outlier in a row: the ball is elsewhere now.
  EXPECT_FALSE(filter.update(percept_at({2.0, 1.0}, 0.02)));
  EXPECT_NEAR(filter.estimate()->position.x(), 2.0, 1e-9);
  EXPECT_EQ(filter.estimate()->percepts, 1);
  filter.reset();
  EXPECT_FALSE(filter.estimate().has_value());
}

TEST(BallFilter, RejectsBadConfig) {
  BallFilterConfig c;
  c.gate_chi2 = 0.0;
  EXPECT_THROW(c.validate(), core::ConfigError);
  c = {};
  c.motion_xy_sd_m = -1.0;
  EXPECT_THROW(BallFilter{c}, core::ConfigError);
}

}  // namespace
}  // namespace cdemo::vision
