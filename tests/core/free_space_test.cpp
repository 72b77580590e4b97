#include "cdemo/core/free_space.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace cdemo::core {
namespace {

TEST(SlotFan, FifteenSlotsOfTwelveDegrees) {
  SlotFan fan(15);
  EXPECT_NEAR(fan.width(), 12.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(fan.centre(0), -84.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(fan.centre(7), 0.0, 1e-12);
  EXPECT_NEAR(fan.centre(14), 84.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_EQ(fan.slot_of(0.0), 7);
  EXPECT_EQ(fan.slot_of(-std::numbers::pi / 2), 0);
  EXPECT_EQ(fan.slot_of(std::numbers::pi / 2), 14);
  EXPECT_EQ(fan.slot_of(2.0), -1);
  EXPECT_THROW(SlotFan(2), std::invalid_argument);
  EXPECT_THROW(SlotFan(33), std::invalid_argument);
}

class StateValidation : public ::testing::Test {
 protected:
  DecisionConfig config;
  ObservedState good = make_open_state(config, 0.0F, 3.0F);
  std::string error_of(const ObservedState& s) {
    auto r = validate_state(s, config);
    return r.ok() ? "" : r.error().message;
  }
};

TEST_F(StateValidation, AcceptsAGoodState) { EXPECT_EQ(error_of(good), ""); }

TEST_F(StateValidation, RejectsWrongSlotCount) {
  auto s = good;
  s.slot_dist.resize(14);
  EXPECT_EQ(error_of(s), "slot_dist has 14 slots, expected 15");
  s = good;
  s.goal_flags.resize(16);
  EXPECT_EQ(error_of(s), "goal_flags has 16 slots, expected 15");
}

TEST_F(StateValidation, RejectsNaNInfiniteNegativeAndOverRange) {
  auto s = good;
  s.slot_dist[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(error_of(s), "slot_dist[3] is NaN");
  s = good;
  s.slot_dist[4] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(error_of(s), "slot_dist[4] is infinite");
  s = good;
  s.slot_dist[5] = -0.1F;
  EXPECT_NE(error_of(s).find("slot_dist[5] is negative"), std::string::npos);
  s = good;
  s.slot_dist[6] = 4.5F;
  EXPECT_NE(error_of(s).find("slot_dist[6] = 4.5"), std::string::npos);
}

TEST_F(StateValidation, RejectsBadGoalValues) {
  auto s = good;
  s.goal_angle = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(error_of(s).find("goal_angle"), std::string::npos);
  s = good;
  s.goal_angle = 4.0F;
  EXPECT_NE(error_of(s).find("goal_angle"), std::string::npos);
  s = good;
  s.goal_dist = -1.0F;
  EXPECT_NE(error_of(s).find("goal_dist"), std::string::npos);
  s = good;
  s.goal_flags[2] = 2;
  EXPECT_EQ(error_of(s), "goal_flags[2] must be 0 or 1");
}

TEST(DecisionConfigValidation, EachKeyIsNamed) {
  auto key_of = [](auto mutate) {
    DecisionConfig c;
    mutate(c);
    try {
      c.validate();
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("valid");
  };
  EXPECT_EQ(key_of([](DecisionConfig& c) { c.gamma = -0.1; }), "gamma");
  EXPECT_EQ(key_of([](DecisionConfig& c) { c.k = 0; }), "k");
  EXPECT_EQ(key_of([](DecisionConfig& c) { c.tau = 1.1; }), "tau");
  EXPECT_EQ(key_of([](DecisionConfig& c) { c.slot_count = 2; }), "slot_count");
  EXPECT_EQ(key_of([](DecisionConfig& c) { c.max_range_m = std::nan(""); }), "max_range_m");
  EXPECT_EQ(key_of([](DecisionConfig& c) {
              c.neighbour_weights = {0, 0, 0};
            }),
            "neighbour_weights");
  EXPECT_EQ(key_of([](DecisionConfig&) {}), "valid");
}

}  // namespace
}  // namespace cdemo::core
