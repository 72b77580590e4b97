#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cdemo/core/selectors.hpp"
#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/sim/policy.hpp"
#include "cdemo/sim/scenario.hpp"
#include "cdemo/sim/simulator.hpp"

namespace cdemo::sim {
namespace {

constexpr double kPi = std::numbers::pi;

SimConfig noiseless() {
  SimConfig c;
  c.noiseless = true;
  return c;
}

// The attacker lined up behind `ball`, facing `heading`.
WorldState scene(const Vec2& ball, double heading, std::vector<Vec2> defenders = {}) {
  WorldState w;
  w.ball = ball;
  w.ball_replacement = Vec2(-1.0, -1.0);
  const Vec2 robot = ball - 0.2 * unit_vector(heading);
  w.attacker = Pose2{robot.x(), robot.y(), heading};
  for (const Vec2& p : defenders) w.defenders.push_back(Defender{p});
  return w;
}

bool has_event(const Simulator& sim, EventKind kind) {
  for (const SimEvent& e : sim.events()) {
    if (e.kind == kind) return true;
  }
  return false;
}

TEST(Kick, FrictionStopsTheBallAtTheNominalDistance) {
  Simulator sim(scene({-2.0, 0.0}, 0.0), noiseless(), 1, 600);
  const KickReport k = sim.kick(KickStrength::kWeak, 0.0);
  EXPECT_EQ(k.variant, KickVariant::kForward);
  EXPECT_EQ(sim.outcome(), Outcome::kNone);
  EXPECT_NEAR((k.end - k.start).norm(), sim.config().kick.weak.distance_mean, 0.03);
  EXPECT_EQ(sim.world().ball_velocity, Vec2::Zero());
  EXPECT_EQ(sim.world().ball, k.end);
  // The roll takes v0 / deceleration seconds plus the kick motion.
  const double a = sim.config().ball.rolling_deceleration;
  const double roll = std::sqrt(2.0 * a * 1.0) / a;
  EXPECT_NEAR(k.duration_s, roll + sim.config().kick.weak.motion_s, 0.1);
  ASSERT_FALSE(sim.trajectory().empty());
  EXPECT_EQ(sim.trajectory().back().kind, SegmentKind::kDribble);
  EXPECT_GT(sim.trajectory().back().points.size(), 10U);
}

TEST(Kick, StrongRollsFartherThanWeak) {
  Simulator weak(scene({-2.5, 0.0}, 0.0), noiseless(), 1, 600);
  Simulator strong(scene({-2.5, 0.0}, 0.0), noiseless(), 1, 600);
  const double dw = (weak.kick(KickStrength::kWeak, 0.0).end - Vec2(-2.5, 0.0)).norm();
  const double ds = (strong.kick(KickStrength::kStrong, 0.0).end - Vec2(-2.5, 0.0)).norm();
  EXPECT_GT(ds, 2.5 * dw);
}

TEST(Kick, BallKickedAtAPostBouncesBack) {
  // Straight at the centre of the left post.
  WorldState w = scene({1.5, 0.7}, 0.0);
  Simulator sim(w, noiseless(), 1, 600);
  const KickReport k = sim.kick(KickStrength::kStrong, 0.0);
  EXPECT_TRUE(has_event(sim, EventKind::kPostHit));
  EXPECT_NE(sim.outcome(), Outcome::kGoal);
  EXPECT_LT(k.end.x(), w.field.half_length() - 0.1);  // came back into the field
}

TEST(Kick, IntoTheGoalIsAGoal) {
  Simulator sim(scene({2.0, 0.1}, 0.0), noiseless(), 1, 600);
  (void)sim.kick(KickStrength::kStrong, 0.0);
  EXPECT_EQ(sim.outcome(), Outcome::kGoal);
  EXPECT_TRUE(sim.finished());
  EXPECT_TRUE(has_event(sim, EventKind::kGoal));
  // Nothing happens after the end.
  const double t = sim.world().time_s;
  EXPECT_EQ(sim.kick(KickStrength::kStrong, 0.0).duration_s, 0.0);
  EXPECT_EQ(sim.world().time_s, t);
}

TEST(Kick, OverTheSideLineIsOut) {
  Simulator sim(scene({0.0, 1.0}, kPi / 2.0), noiseless(), 1, 600);
  (void)sim.kick(KickStrength::kStrong, kPi / 2.0);
  EXPECT_EQ(sim.outcome(), Outcome::kOut);
}

TEST(Kick, WideOfTheGoalIsMissed) {
  Simulator sim(scene({1.5, 1.4}, 0.0), noiseless(), 1, 600);
  (void)sim.kick(KickStrength::kStrong, 0.0);
  EXPECT_EQ(sim.outcome(), Outcome::kMissed);
}

TEST(Kick, IntoTheOwnGoalIsAnOwnGoalAndBesideItOut) {
  Simulator own(scene({-2.0, 0.0}, kPi), noiseless(), 1, 600);
  (void)own.kick(KickStrength::kStrong, kPi);
  EXPECT_EQ(own.outcome(), Outcome::kOwnGoal);
  Simulator beside(scene({-2.0, 1.4}, kPi), noiseless(), 1, 600);
  (void)beside.kick(KickStrength::kStrong, kPi);
  EXPECT_EQ(beside.outcome(), Outcome::kOut);
}

TEST(Kick, IntoADefenderIsAFoulAndTheBallGoesBack) {
  Simulator sim(scene({0.0, 0.0}, 0.0, {{1.0, 0.0}}), noiseless(), 1, 600);
  const KickReport k = sim.kick(KickStrength::kStrong, 0.0);
  EXPECT_EQ(k.fouls, 1);
  EXPECT_EQ(sim.fouls(), 1);
  EXPECT_EQ(sim.outcome(), Outcome::kNone);  // the trial goes on
  EXPECT_EQ(sim.world().ball, Vec2(-1.0, -1.0));
  EXPECT_TRUE(has_event(sim, EventKind::kFoul));
  ASSERT_GE(sim.trajectory().size(), 2U);
  const TrajectorySegment& shot = sim.trajectory()[sim.trajectory().size() - 2];
  const TrajectorySegment& back = sim.trajectory().back();
  EXPECT_EQ(shot.kind, SegmentKind::kShot);
  EXPECT_NEAR(shot.points.back().x(), 1.0 - 0.15 - kBallRadius, 0.03);
  EXPECT_EQ(back.kind, SegmentKind::kReplacement);
  EXPECT_EQ(back.points.back(), Vec2(-1.0, -1.0));
}

TEST(Kick, KickKindFollowsTheBearing) {
  SimConfig c = noiseless();
  Simulator fwd(scene({-1.0, 0.0}, 0.0), c, 1, 600);
  EXPECT_EQ(fwd.kick(KickStrength::kWeak, 0.3).variant, KickVariant::kForward);
  Simulator left(scene({-1.0, 0.0}, 0.0), c, 1, 600);
  const KickReport l = left.kick(KickStrength::kWeak, 1.2);
  EXPECT_EQ(l.variant, KickVariant::kSideLeft);
  EXPECT_NEAR(std::atan2(l.end.y() - l.start.y(), l.end.x() - l.start.x()), 1.2, 1e-6);
  EXPECT_NEAR((l.end - l.start).norm(), c.kick.weak.distance_mean * c.kick.side_distance_factor,
              0.03);
  Simulator right(scene({-1.0, 0.0}, 0.0), c, 1, 600);
  EXPECT_EQ(right.kick(KickStrength::kWeak, -1.2).variant, KickVariant::kSideRight);
  // Behind the robot: it turns around the ball first, which costs time.
  Simulator back(scene({-1.0, 0.0}, 0.0), c, 1, 600);
  const KickReport b = back.kick(KickStrength::kWeak, kPi);
  EXPECT_EQ(b.variant, KickVariant::kForward);
  EXPECT_NEAR(back.world().attacker.heading, kPi, 1e-9);
  EXPECT_GT(b.duration_s, kPi / c.kick.orbit_rate);
}

TEST(Kick, NoisyKicksScatter) {
  double min_bearing = 10.0;
  double max_bearing = -10.0;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    Simulator sim(scene({-2.5, 0.0}, 0.0), SimConfig{}, seed, 600);
    const KickReport k = sim.kick(KickStrength::kWeak, 0.0);
    min_bearing = std::min(min_bearing, k.actual_bearing);
    max_bearing = std::max(max_bearing, k.actual_bearing);
  }
  EXPECT_LT(min_bearing, -0.05);
  EXPECT_GT(max_bearing, 0.05);
}

TEST(Clock, TimeLimitEndsTheTrial) {
  Simulator sim(scene({-2.0, 0.0}, 0.0), noiseless(), 1, 5.0);
  (void)sim.walk_to(Pose2{0.0, 0.0, 0.0});
  EXPECT_EQ(sim.outcome(), Outcome::kTimeout);
  EXPECT_DOUBLE_EQ(sim.world().time_s, 5.0);
  EXPECT_FALSE(sim.wait(1.0));
}

TEST(Walk, StraightWalkTakesDistanceOverSpeed) {
  WorldState w;
  w.attacker = Pose2{-2.0, 0.0, 0.0};
  w.ball = Vec2(2.5, 1.5);
  Simulator sim(w, noiseless(), 1, 600);
  const StepReport r = sim.walk_to(Pose2{0.0, 0.0, 0.0});
  const WalkConfig& c = sim.config().walk;
  EXPECT_NEAR(r.duration_s, 2.0 / c.forward_speed + c.start_stop_s, 1e-9);
  EXPECT_NEAR(sim.world().attacker.x, 0.0, 1e-12);
  // Turning on the spot.
  const StepReport turn = sim.walk_to(Pose2{0.0, 0.0, kPi / 2.0});
  EXPECT_NEAR(turn.duration_s, (kPi / 2.0) / c.turn_rate + c.start_stop_s, 1e-9);
  // Sideways steps are slower than forward ones.
  const StepReport side = sim.walk_to(Pose2{0.3, 0.0, kPi / 2.0});
  EXPECT_NEAR(side.duration_s, 0.3 / c.sideways_speed + c.start_stop_s, 1e-9);
}

TEST(Walk, DetoursAroundADefenderWithoutTouching) {
  WorldState w;
  w.attacker = Pose2{-1.0, 0.0, 0.0};
  w.ball = Vec2(2.5, 1.5);
  w.defenders.push_back(Defender{Vec2(0.0, 0.05)});
  Simulator sim(w, noiseless(), 1, 600);
  const StepReport r = sim.walk_to(Pose2{1.0, 0.0, 0.0});
  EXPECT_EQ(r.fouls, 0);
  EXPECT_EQ(sim.fouls(), 0);
  EXPECT_NEAR(sim.world().attacker.x, 1.0, 1e-9);
  const TrajectorySegment& walk = sim.trajectory().back();
  ASSERT_GT(walk.points.size(), 2U);  // waypoints around the defender
  for (std::size_t i = 1; i < walk.points.size(); ++i) {
    const Vec2 a = walk.points[i - 1];
    const Vec2 b = walk.points[i];
    for (double t = 0.0; t <= 1.0; t += 0.01) {
      EXPECT_GE((a + t * (b - a) - Vec2(0.0, 0.05)).norm(), 2.0 * w.body.radius);
    }
  }
  EXPECT_GT(r.duration_s, 2.0 / sim.config().walk.forward_speed + sim.config().walk.start_stop_s);
}

TEST(Walk, WalkingIntoADefenderIsAFoul) {
  WorldState w;
  w.attacker = Pose2{-1.0, 0.0, 0.0};
  w.ball = Vec2(0.5, 0.5);
  w.ball_replacement = Vec2(-0.5, -0.5);
  w.defenders.push_back(Defender{Vec2(0.0, 0.0)});
  Simulator sim(w, noiseless(), 1, 600);
  // The target itself is touching the defender, so no detour can help.
  const StepReport r = sim.walk_to(Pose2{-0.2, 0.0, 0.0});
  EXPECT_EQ(r.fouls, 1);
  EXPECT_EQ(sim.world().ball, Vec2(-0.5, -0.5));
  EXPECT_GE(sim.world().attacker.position().norm(), 2.0 * w.body.radius);
}

TEST(Walk, ApproachEndsBehindTheBallFacingIt) {
  WorldState w;
  w.attacker = Pose2{-2.0, -1.0, 1.0};
  w.ball = Vec2(0.0, 0.0);
  Simulator sim(w, noiseless(), 1, 600);
  (void)sim.approach_ball();
  const Pose2 a = sim.world().attacker;
  const Vec2 to_ball = sim.world().ball - a.position();
  EXPECT_NEAR(to_ball.norm(), sim.config().approach.behind_distance, 1e-9);
  EXPECT_NEAR(normalize_angle(std::atan2(to_ball.y(), to_ball.x()) - a.heading), 0.0, 1e-9);
  const StepReport lu = sim.line_up();
  EXPECT_NEAR(lu.duration_s, sim.config().line_up.mean_s, 1e-9);
}

TEST(Head, ScanPansAcrossAndReportsEachImage) {
  WorldState w;
  w.ball = Vec2(1.0, 0.0);
  Simulator sim(w, noiseless(), 1, 600);
  std::vector<double> pans;
  const StepReport r =
      sim.scan_free_space([&](const WorldState& s) { pans.push_back(s.head_pan); });
  const HeadConfig& h = sim.config().head;
  ASSERT_EQ(pans.size(), static_cast<std::size_t>(h.scan_steps));
  EXPECT_NEAR(pans.front(), h.pan_limit, 1e-12);
  EXPECT_NEAR(pans.back(), -h.pan_limit, 1e-12);
  EXPECT_DOUBLE_EQ(sim.world().head_pan, 0.0);
  EXPECT_NEAR(r.duration_s, 4.0 * h.pan_limit / h.pan_speed + h.scan_steps * h.dwell_s, 1e-9);
}

TEST(Head, SearchTurnsTowardsABallBehind) {
  WorldState w;
  w.attacker = Pose2{0.0, 0.0, 0.0};
  w.ball = Vec2(-1.0, 0.0);
  Simulator sim(w, noiseless(), 1, 600);
  EXPECT_FALSE(sim.ball_findable());
  const StepReport r = sim.search_ball();
  EXPECT_TRUE(sim.ball_findable());
  EXPECT_GT(r.duration_s, kPi / sim.config().walk.turn_rate);
}

TEST(Determinism, SameSeedSameTrialDifferentSeedsDiffer) {
  const Scenario s = [] {
    Scenario sc;
    sc.name = "d";
    sc.attacker = Pose2{-0.5, 0.0, 0.0};
    sc.defenders = {{0.7, 0.0}, {1.5, 0.65}, {1.5, -0.65}};
    return sc;
  }();
  const core::HandCodedSelectors selectors(core::DecisionConfig{});
  auto run = [&](std::uint64_t seed) {
    Simulator sim(initial_world(s), SimConfig{}, seed, 600);
    play_hand_coded(sim, selectors, kDefaultRayStep);
    return sim;
  };
  const Simulator a = run(trial_seed(5, 0));
  const Simulator b = run(trial_seed(5, 0));
  EXPECT_TRUE(a.finished());
  EXPECT_EQ(a.outcome(), b.outcome());
  EXPECT_EQ(a.world().time_s, b.world().time_s);
  EXPECT_EQ(a.world().ball, b.world().ball);
  EXPECT_EQ(a.fouls(), b.fouls());
  ASSERT_EQ(a.trajectory().size(), b.trajectory().size());
  for (std::size_t i = 0; i < a.trajectory().size(); ++i) {
    EXPECT_EQ(a.trajectory()[i].points, b.trajectory()[i].points);
  }
  int differing = 0;
  for (std::uint32_t t = 1; t < 6; ++t) {
    const Simulator c = run(trial_seed(5, t));
    differing += c.world().time_s != a.world().time_s ? 1 : 0;
  }
  EXPECT_GE(differing, 4);
}

TEST(Config, ValidateNamesTheKey) {
  SimConfig c;
  c.walk.forward_speed = 0.0;
  try {
    c.validate();
    FAIL() << "expected ConfigError";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "walk.forward_speed");
  }
  SimConfig k;
  k.kick.strong.direction_sd = -1.0;
  EXPECT_THROW(k.validate(), core::ConfigError);
  EXPECT_THROW(Simulator(WorldState{}, SimConfig{}, 1, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::sim
