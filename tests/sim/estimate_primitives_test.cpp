// The simulator's estimate-driven primitives: commands in the robot frame, the true ball
// only in the kick's physics (FootContactConfig).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cdemo/sim/simulator.hpp"

namespace cdemo::sim {
namespace {

SimConfig noiseless() {
  SimConfig c;
  c.noiseless = true;
  return c;
}

// The attacker exactly behind `ball` at the kicking spot, facing +x, no defenders.
WorldState lined_up(const Vec2& ball) {
  WorldState w;
  w.ball = ball;
  w.ball_replacement = Vec2(-1.0, -1.0);
  w.attacker = Pose2{ball.x() - 0.2, ball.y(), 0.0};
  return w;
}

TEST(EstimateDrivenKick, AnExactBeliefKicksLikeTheTruthBasedKick) {
  for (std::uint64_t seed : {1ULL, 2ULL, 3ULL}) {
    Simulator truth(lined_up({-1.0, 0.0}), SimConfig{}, seed, 600.0);
    Simulator believed(lined_up({-1.0, 0.0}), SimConfig{}, seed, 600.0);
    const auto a = truth.kick(KickStrength::kWeak, 0.3);
    const auto b = believed.kick_believed(KickStrength::kWeak, 0.3, Vec2(0.2, 0.0));
    EXPECT_TRUE(b.touched);
    EXPECT_NEAR(a.actual_bearing, b.actual_bearing, 1e-12);
    EXPECT_NEAR((a.end - b.end).norm(), 0.0, 1e-9);
    EXPECT_NEAR(b.contact_offset.norm(), 0.0, 1e-9);
  }
}

TEST(EstimateDrivenKick, AnOffCentreContactDeflectsAndShortensTheKick) {
  // The robot believes the ball 2 cm to the right of where it is: the foot meets it
  // 2 cm left of its centre line.
  Simulator sim(lined_up({-1.0, 0.0}), noiseless(), 1, 600.0);
  const auto r = sim.kick_believed(KickStrength::kWeak, 0.0, Vec2(0.2, -0.02));
  ASSERT_TRUE(r.touched);
  const FootContactConfig& c = sim.foot_contact();
  const double deflection = std::asin(0.02 / (c.toe_radius + kBallRadius));
  EXPECT_NEAR(r.contact_offset.y(), 0.02, 1e-9);
  EXPECT_NEAR(r.actual_bearing, deflection, 1e-9);
  EXPECT_NEAR(r.nominal_distance, 1.0 * std::cos(deflection) * std::cos(deflection), 1e-9);
}

TEST(EstimateDrivenKick, ABallBeyondTheFootsReachIsMissedAndStaysPut) {
  Simulator sim(lined_up({-1.0, 0.0}), noiseless(), 1, 600.0);
  const auto wide = sim.kick_believed(KickStrength::kStrong, 0.0, Vec2(0.2, 0.06));
  EXPECT_FALSE(wide.touched);
  EXPECT_EQ(sim.missed_contacts(), 1);
  EXPECT_EQ(sim.kicks(), 0);
  EXPECT_NEAR((sim.world().ball - Vec2(-1.0, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_GT(wide.duration_s, 0.0);  // the motion was played
  // Believed 6 cm too near: the swing ends before the ball.
  Simulator near(lined_up({-1.0, 0.0}), noiseless(), 1, 600.0);
  EXPECT_FALSE(near.kick_believed(KickStrength::kWeak, 0.0, Vec2(0.14, 0.0)).touched);
  // Met late (3 cm farther): the ball goes, shorter.
  Simulator late(lined_up({-1.0, 0.0}), noiseless(), 1, 600.0);
  const auto r = late.kick_believed(KickStrength::kWeak, 0.0, Vec2(0.17, 0.0));
  ASSERT_TRUE(r.touched);
  const double loss = late.foot_contact().late_distance_loss * std::pow(0.03 / 0.05, 2);
  EXPECT_NEAR(r.nominal_distance, 1.0 * (1.0 - loss), 1e-9);
}

TEST(EstimateDrivenSkills, MoveTheRobotAsCommandedInItsFrame) {
  WorldState w = lined_up({0.0, 0.0});
  w.attacker = Pose2{-1.0, 0.5, std::numbers::pi / 2.0};
  Simulator sim(w, noiseless(), 1, 600.0);
  (void)sim.walk_relative(Pose2{0.3, -0.1, -0.5});
  // Forward is +y in the field, right of it is +x.
  EXPECT_NEAR(sim.world().attacker.x, -0.9, 1e-9);
  EXPECT_NEAR(sim.world().attacker.y, 0.8, 1e-9);
  EXPECT_NEAR(sim.world().attacker.heading, std::numbers::pi / 2.0 - 0.5, 1e-9);
  const double t = sim.world().time_s;
  (void)sim.turn_in_place(0.7);
  EXPECT_NEAR(sim.world().attacker.heading, std::numbers::pi / 2.0 + 0.2, 1e-9);
  EXPECT_NEAR(sim.world().time_s - t,
              0.7 / sim.config().walk.turn_rate + sim.config().walk.start_stop_s, 1e-9);
  (void)sim.look(0.5, 0.3);
  EXPECT_DOUBLE_EQ(sim.world().head_pan, 0.5);
  EXPECT_DOUBLE_EQ(sim.world().head_tilt, 0.3);
}

TEST(EstimateDrivenSkills, LineUpPutsTheBelievedBallAtTheKickingSpot) {
  WorldState w = lined_up({0.0, 0.0});
  w.attacker = Pose2{-0.3, 0.1, 0.0};
  Simulator sim(w, noiseless(), 1, 600.0);
  // Believed 5 cm off the truth (at (0.0, 0.05) in the field): the robot ends behind that.
  const auto r = sim.line_up_to(Vec2(0.3, -0.05));
  EXPECT_GE(r.duration_s, sim.config().line_up.min_s);
  EXPECT_NEAR(sim.world().attacker.x, -0.2, 1e-9);
  EXPECT_NEAR(sim.world().attacker.y, 0.05, 1e-9);
  EXPECT_NEAR(sim.world().attacker.heading, 0.0, 1e-12);
  EXPECT_NEAR((sim.world().ball - Vec2(0.0, 0.0)).norm(), 0.0, 1e-12);  // untouched
}

TEST(FootContactConfigTest, RejectsBadValues) {
  FootContactConfig c;
  c.max_across = -1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.max_long = 0.0;
  EXPECT_THROW(Simulator(lined_up({0.0, 0.0}), SimConfig{}, 1, 600.0, c), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::sim
