#include "cdemo/core/similarity.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace cdemo::core {
namespace {

class SimilarityTest : public ::testing::Test {
 protected:
  DecisionConfig config;
  ObservedState open(float goal_angle, float goal_dist = 3.0F) {
    return make_open_state(config, goal_angle, goal_dist);
  }
};

TEST_F(SimilarityTest, IdenticalStatesAreFullySimilar) {
  StateSimilarity sim(config);
  auto a = open(0.0F);
  a.slot_dist[3] = 1.0F;
  EXPECT_DOUBLE_EQ(sim.similarity(a, a), 1.0);
}

TEST_F(SimilarityTest, AlignedComparisonCountsTheGoalSlotTwice) {
  StateSimilarity sim(config);
  auto a = open(0.0F);  // goal slot 7
  auto b = open(0.0F);
  b.slot_dist[7] = 3.0F;  // |4 - 3| = 1 in the goal slot only
  // 15 pairs + the goal slot again = 16 terms, the goal slot contributes twice.
  EXPECT_NEAR(sim.difference(a, b), 2.0 / 16.0, 1e-9);
  EXPECT_NEAR(sim.similarity(a, b), std::exp(-5.0 * (2.0 / 16.0) * (2.0 / 16.0)), 1e-9);
}

TEST_F(SimilarityTest, GoalSlotOnceOption) {
  DecisionConfig once = config;
  once.goal_slot_counting = GoalSlotCounting::kOnce;
  StateSimilarity sim(once);
  auto a = open(0.0F);
  auto b = open(0.0F);
  b.slot_dist[7] = 3.0F;
  EXPECT_NEAR(sim.difference(a, b), 1.0 / 15.0, 1e-9);
}

TEST_F(SimilarityTest, LinearExponentOption) {
  DecisionConfig linear = config;
  linear.exponent = SimilarityExponent::kLinear;
  StateSimilarity sim(linear);
  EXPECT_NEAR(sim.similarity_from_difference(0.2), std::exp(-5.0 * 0.2), 1e-12);
  StateSimilarity squared(config);
  EXPECT_NEAR(squared.similarity_from_difference(0.2), std::exp(-5.0 * 0.04), 1e-12);
}

TEST_F(SimilarityTest, AlignmentShiftsByTheGoalSlots) {
  StateSimilarity sim(config);
  // Current goal in slot 7, stored goal in slot 9: s1 = s2 - 2.
  auto current = open(0.0F);
  auto demo = open(0.45F);  // slot of 0.45 rad = floor((0.45 + pi/2) / (pi/15)) = 9
  ASSERT_EQ(SlotFan(15).slot_of(0.45), 9);
  for (int i = 0; i < 15; ++i) {
    current.slot_dist[static_cast<std::size_t>(i)] = 0.2F * static_cast<float>(i % 5);
  }
  // Make the stored state the current one shifted by +2 slots: identical after alignment.
  for (int i = 0; i < 15; ++i) {
    const int src = i - 2;
    demo.slot_dist[static_cast<std::size_t>(i)] =
        src >= 0 ? current.slot_dist[static_cast<std::size_t>(src)] : 3.9F;
  }
  EXPECT_NEAR(sim.difference(current, demo), 0.0, 1e-9);
  // Overlap: s1 in [0, 12] (13 pairs) + goal slot again = 14 terms.
  demo.slot_dist[9] += 1.4F;  // the stored goal slot
  EXPECT_NEAR(sim.difference(current, demo), 2.0 * 1.4 / 14.0, 1e-6);
}

TEST_F(SimilarityTest, GoalBehindComparesFromTheRightmostSlot) {
  StateSimilarity sim(config);
  auto current = open(2.5F);
  auto demo = open(0.0F);
  demo.slot_dist[0] = 3.0F;
  EXPECT_NEAR(sim.difference(current, demo), 1.0 / 15.0, 1e-9);
}

TEST_F(SimilarityTest, StoredGoalBehindAlsoComparesPlainly) {
  StateSimilarity sim(config);
  auto current = open(0.0F);
  auto demo = open(-2.5F);
  demo.slot_dist[14] = 2.0F;
  EXPECT_NEAR(sim.difference(current, demo), 2.0 / 15.0, 1e-9);
}

TEST_F(SimilarityTest, GoalAtTheEdgeSlots) {
  StateSimilarity sim(config);
  auto a = open(-1.55F);  // slot 0
  auto b = open(1.55F);   // slot 14
  // Only s1 = 0, s2 = 14 overlaps, counted twice.
  a.slot_dist[0] = 1.0F;
  b.slot_dist[14] = 2.0F;
  EXPECT_NEAR(sim.difference(a, b), 1.0, 1e-9);
}

TEST_F(SimilarityTest, ThresholdScaleMatchesThePaper) {
  // tau = 0.9 with K = 5 and a squared diff: states must differ by less than ~14.5 cm.
  StateSimilarity sim(config);
  EXPECT_GT(sim.similarity_from_difference(0.14), 0.9);
  EXPECT_LT(sim.similarity_from_difference(0.15), 0.9);
}

}  // namespace
}  // namespace cdemo::core
