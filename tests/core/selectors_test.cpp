#include "cdemo/core/selectors.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace cdemo::core {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

class SelectorsTest : public ::testing::Test {
 protected:
  DecisionConfig config;
  HandCodedSelectors selectors{config};
  SlotFan fan{15};

  ObservedState open(float goal_angle, float goal_dist) {
    return make_open_state(config, goal_angle, goal_dist);
  }
};

TEST_F(SelectorsTest, ShootsWhenGoalSlotsAreClear) {
  auto state = open(0.0F, 3.0F);
  EXPECT_EQ(selectors.select_action(state), Action::kShoot);
}

TEST_F(SelectorsTest, DribblesWhenAGoalSlotIsBlockedCloserThanHalfTheGoalDistance) {
  auto state = open(0.0F, 3.0F);
  state.slot_dist[7] = 1.4F;  // 3.0 - 1.4 = 1.6 > 0.5 * 3.0
  EXPECT_EQ(selectors.select_action(state), Action::kDribble);
}

TEST_F(SelectorsTest, ObstacleAtExactlyHalfTheGoalDistanceDoesNotBlock) {
  auto state = open(0.0F, 3.0F);
  state.slot_dist[7] = 1.5F;  // distDiff == gamma * goalDist: not strictly greater
  EXPECT_EQ(selectors.select_action(state), Action::kShoot);
}

TEST_F(SelectorsTest, ObstacleOutsideGoalSlotsDoesNotBlock) {
  auto state = open(0.0F, 3.0F);
  state.slot_dist[2] = 0.3F;
  EXPECT_EQ(selectors.select_action(state), Action::kShoot);
}

TEST_F(SelectorsTest, AnyFlaggedGoalSlotCanBlock) {
  auto state = open(0.0F, 3.0F);
  state.goal_flags[6] = state.goal_flags[8] = 1;
  state.slot_dist[8] = 1.0F;
  EXPECT_EQ(selectors.select_action(state), Action::kDribble);
}

TEST_F(SelectorsTest, DribblesWhenGoalIsBehind) {
  EXPECT_EQ(selectors.select_action(open(2.0F, 3.0F)), Action::kDribble);
  EXPECT_EQ(selectors.select_action(open(-2.0F, 3.0F)), Action::kDribble);
}

TEST_F(SelectorsTest, GoalBehindOnTheLeftPicksTheLeftmostSlot) {
  EXPECT_EQ(selectors.select_dribble_slot(open(2.5F, 3.0F)), 14);
}

TEST_F(SelectorsTest, GoalBehindOnTheRightPicksTheRightmostSlot) {
  EXPECT_EQ(selectors.select_dribble_slot(open(-2.5F, 3.0F)), 0);
}

TEST_F(SelectorsTest, GoalStraightBehindTiesToTheLeftmostSlot) {
  // +pi and -pi are one direction, equally far (angularly) from both edge centres:
  // the printed `<` sends the tie to slot N-1 whatever the sign.
  EXPECT_EQ(selectors.select_dribble_slot(open(kPi, 3.0F)), 14);
  EXPECT_EQ(selectors.select_dribble_slot(open(-kPi, 3.0F)), 14);
}

TEST_F(SelectorsTest, DribblePicksTheBestWeightedSlot) {
  auto state = open(0.0F, 3.0F);
  for (auto& d : state.slot_dist) d = 1.0F;
  state.slot_dist[3] = 3.0F;
  state.slot_dist[4] = 3.0F;
  state.slot_dist[10] = 4.0F;
  // Scores: slot 3 = 0.25 + 1.5 + 0.75, slot 4 = 0.75 + 1.5 + 0.25, slot 10 = 0.25 + 2 + 0.25;
  // all 2.5, and a tie keeps the first (rightmost) slot.
  EXPECT_EQ(selectors.select_dribble_slot(state), 3);
  state.slot_dist[10] = 4.2F;
  EXPECT_EQ(selectors.select_dribble_slot(state), 10);
}

TEST_F(SelectorsTest, DribbleNeverPicksAnEdgeSlotWhenGoalIsInFront) {
  auto state = open(0.0F, 3.0F);
  for (auto& d : state.slot_dist) d = 0.5F;
  state.slot_dist[0] = 4.0F;
  state.slot_dist[14] = 4.0F;
  const int slot = selectors.select_dribble_slot(state);
  EXPECT_TRUE(slot == 1 || slot == 13) << slot;
  EXPECT_EQ(slot, 1);  // tie between 1 and 13: the rightmost
}

TEST_F(SelectorsTest, AllBlockedGoesStraightAhead) {
  auto state = open(0.0F, 3.0F);
  for (auto& d : state.slot_dist) d = 0.0F;
  EXPECT_EQ(selectors.select_dribble_slot(state), 7);
}

TEST_F(SelectorsTest, GoalSlotAtTheFirstAndLastSlot) {
  auto right = open(-1.55F, 2.0F);
  EXPECT_EQ(goal_slot(right, fan, GoalSlotRule::kContainsGoalCentre), 0);
  auto left = open(1.55F, 2.0F);
  EXPECT_EQ(goal_slot(left, fan, GoalSlotRule::kContainsGoalCentre), 14);
  left.slot_dist[14] = 0.5F;
  EXPECT_EQ(selectors.select_action(left), Action::kDribble);
}

TEST_F(SelectorsTest, MiddleFlaggedGoalSlotRule) {
  auto state = open(0.05F, 3.0F);
  state.goal_flags.assign(15, 0);
  state.goal_flags[6] = state.goal_flags[7] = state.goal_flags[8] = 1;
  EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged), 7);
  state.goal_flags[9] = 1;  // even count: the lower of the two middle slots
  EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged), 7);
  state.goal_flags.assign(15, 0);
  EXPECT_EQ(goal_slot(state, fan, GoalSlotRule::kMiddleFlagged), -1);
}

TEST(SelectorsConfig, InvalidConfigIsRefusedWithItsKey) {
  DecisionConfig config;
  config.gamma = 1.5;
  try {
    HandCodedSelectors selectors(config);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "gamma");
  }
}

}  // namespace
}  // namespace cdemo::core
