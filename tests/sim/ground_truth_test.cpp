#include "cdemo/sim/ground_truth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "cdemo/core/free_space.hpp"

namespace cdemo::sim {
namespace {

constexpr double kPi = std::numbers::pi;

WorldState empty_world() {
  WorldState w;
  w.ball = Vec2(5.0, 5.0);  // the ball is no obstacle anyway
  return w;
}

core::ObservedState observe(const WorldState& w, const Pose2& at) {
  const core::DecisionConfig config;
  core::ObservedState s = observe_truth(w, config, at);
  const Result<void> valid = core::validate_state(s, config);
  EXPECT_TRUE(valid.ok()) << valid.error().message;
  return s;
}

TEST(GroundTruth, DefenderStraightAheadAtOneMetre) {
  WorldState w = empty_world();
  w.defenders.push_back(Defender{Vec2(0.0, 0.0)});
  const core::ObservedState s = observe(w, Pose2{-1.0, 0.0, 0.0});
  // Middle slot: the defender's near surface, 1 m minus its radius.
  EXPECT_NEAR(s.slot_dist[7], 0.85, 0.005);
  // Its circle spans +-8.6 deg, reaching into both neighbours a little farther off.
  EXPECT_LT(s.slot_dist[6], 0.9);
  EXPECT_LT(s.slot_dist[8], 0.9);
  EXPECT_NEAR(s.slot_dist[6], s.slot_dist[8], 1e-4);
  EXPECT_GT(s.slot_dist[5], 2.0);
  EXPECT_GT(s.slot_dist[9], 2.0);
  EXPECT_NEAR(s.goal_angle, 0.0, 1e-6);
  EXPECT_NEAR(s.goal_dist, 4.0, 1e-5);
}

TEST(GroundTruth, OpenFieldTowardsTheGoal) {
  const WorldState w = empty_world();
  const core::ObservedState s = observe(w, Pose2{0.0, 0.0, 0.0});
  // Posts at +-13.1 deg from the centre spot: slots 6, 7 and 8 hold the goal.
  for (int i = 0; i < 15; ++i) {
    EXPECT_EQ(s.goal_flags[static_cast<std::size_t>(i)], (i >= 6 && i <= 8) ? 1 : 0) << i;
  }
  // Straight ahead the ray ends at the goal's back net.
  EXPECT_NEAR(s.slot_dist[7], 3.5, 0.02);
  // Sideways the carpet ends 2 m + half a line + 0.7 m away.
  EXPECT_NEAR(s.slot_dist[14], 2.725, 0.001);
  EXPECT_NEAR(s.slot_dist[0], 2.725, 0.001);
  // The end of the carpet diagonally is past the 4 m cap.
  EXPECT_FLOAT_EQ(s.slot_dist[4], 4.0F);
}

TEST(GroundTruth, GoalPostIsAnObstacle) {
  const WorldState w = empty_world();
  // Looking along the left post from 1 m in front of it.
  const core::ObservedState s = observe(w, Pose2{2.0, 0.7, 0.0});
  EXPECT_NEAR(s.slot_dist[7], 1.0 - w.field.goal_post_radius, 0.005);
}

TEST(GroundTruth, SideNetIsAnObstacle) {
  const WorldState w = empty_world();
  // Standing beside the goal, looking across at the outside of the side net.
  const core::ObservedState s = observe(w, Pose2{3.25, 1.5, -kPi / 2.0});
  EXPECT_NEAR(s.slot_dist[7], 0.8, 0.005);
}

TEST(GroundTruth, GoalBehindTheRobot) {
  const WorldState w = empty_world();
  const core::ObservedState s = observe(w, Pose2{0.0, 0.0, kPi});
  EXPECT_TRUE(core::goal_behind(s.goal_angle));
  EXPECT_NEAR(std::abs(s.goal_angle), kPi, 1e-5);
  for (std::uint8_t f : s.goal_flags) EXPECT_EQ(f, 0);
  // Looking at the own goal: its back net straight ahead.
  EXPECT_NEAR(s.slot_dist[7], 3.5, 0.02);
}

TEST(GroundTruth, GoalToTheSide) {
  const WorldState w = empty_world();
  const core::ObservedState s = observe(w, Pose2{0.0, 0.0, kPi / 2.0});
  EXPECT_NEAR(s.goal_angle, -kPi / 2.0, 1e-5);
  EXPECT_EQ(s.goal_flags[0], 1);
  EXPECT_EQ(s.goal_flags[1], 1);
  EXPECT_EQ(s.goal_flags[14], 0);
  EXPECT_NEAR(s.slot_dist[7], 2.725, 0.001);
}

TEST(GroundTruth, CapAndSlotCountFollowTheConfig) {
  WorldState w = empty_world();
  core::DecisionConfig config;
  config.slot_count = 9;
  config.max_range_m = 1.5;
  const core::ObservedState s = observe_truth(w, config, Pose2{0.0, 0.0, 0.0});
  ASSERT_EQ(s.slot_dist.size(), 9U);
  for (float d : s.slot_dist) EXPECT_FLOAT_EQ(d, 1.5F);
  EXPECT_TRUE(core::validate_state(s, config).ok());
}

TEST(GroundTruth, RandomPosesAlwaysGiveValidStates) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> x(-3.0, 3.0);
  std::uniform_real_distribution<double> y(-2.0, 2.0);
  std::uniform_real_distribution<double> h(-kPi, kPi);
  const core::DecisionConfig config;
  for (int i = 0; i < 300; ++i) {
    WorldState w = empty_world();
    for (int d = 0; d < 3; ++d) w.defenders.push_back(Defender{Vec2(x(rng), y(rng))});
    const core::ObservedState s = observe_truth(w, config, Pose2{x(rng), y(rng), h(rng)});
    const Result<void> valid = core::validate_state(s, config);
    ASSERT_TRUE(valid.ok()) << valid.error().message;
  }
}

TEST(GroundTruth, RejectsABadRayStep) {
  EXPECT_THROW((void)observe_truth(empty_world(), core::DecisionConfig{}, Pose2{}, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::sim
