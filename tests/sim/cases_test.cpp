#include <gtest/gtest.h>

#include <set>
#include <string>

#include "cdemo/core/selectors.hpp"
#include "cdemo/sim/ground_truth.hpp"
#include "cdemo/sim/policy.hpp"
#include "cdemo/sim/scenario.hpp"
#include "support/test_support.hpp"

// The shipped placements of Section V against the paper's description of the
// hand-coded behaviour (Algorithm 1 with gamma = 0.5, Algorithm 2).
namespace cdemo::sim {
namespace {

Scenario load(const std::string& name) {
  const Result<Scenario> r = load_scenario(test::source_path("scenarios/" + name + ".yaml"));
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? r.value() : Scenario{};
}

SimConfig noiseless() {
  SimConfig c;
  c.noiseless = true;
  return c;
}

struct Situation {
  core::ObservedState state;
  core::Action action = core::Action::kShoot;
  int slot = -1;
};

// Brings the robot to its next decision and reads the hand-coded answer there.
Situation decide_here(Simulator& sim, const core::HandCodedSelectors& selectors) {
  EXPECT_TRUE(prepare_decision(sim));
  Situation s;
  s.state = observe_truth(sim.world(), selectors.config(), sim.world().attacker);
  s.action = selectors.select_action(s.state);
  s.slot = selectors.select_dribble_slot(s.state);
  return s;
}

// What a noiseless shot from the robot's current spot would do.
Outcome shot_outcome(const Simulator& sim) {
  Simulator copy = sim;
  (void)shoot(copy);
  return copy.fouls() > sim.fouls() ? Outcome::kNone : copy.outcome();
}

class Cases : public ::testing::Test {
 protected:
  core::HandCodedSelectors selectors_{core::DecisionConfig{}};
};

TEST_F(Cases, AllLoadWithThreeDefendersAndDistinctSeeds) {
  std::set<std::uint64_t> seeds;
  for (const char* name : {"case1", "case2", "case3"}) {
    const Scenario s = load(name);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.defenders.size(), 3U);
    EXPECT_DOUBLE_EQ(s.time_limit_s, 600.0);
    EXPECT_LT(s.attacker.x, s.ball.x());  // behind the ball, in its own half
    EXPECT_LE(s.ball.norm(), 0.1);        // at the centre spot
    seeds.insert(s.seed);
  }
  EXPECT_EQ(seeds.size(), 3U);
}

TEST_F(Cases, Case1PlacementFollowsTheText) {
  const Scenario s = load("case1");
  const FieldGeometry f;
  const double circle = f.centre_circle_diameter / 2.0;
  EXPECT_NEAR(s.defenders[0].norm(), circle, 0.01);
  EXPECT_NEAR(s.defenders[1].norm(), circle, 0.01);
  // The corridor between them: narrower than a robot, wider than the ball.
  const double gap = (s.defenders[0] - s.defenders[1]).norm() - 2.0 * RobotBody{}.radius;
  EXPECT_GT(gap, 2.0 * kBallRadius);
  EXPECT_LT(gap, 2.0 * RobotBody{}.radius);
  EXPECT_NEAR(s.defenders[2].x(), f.opponent_penalty_mark().x(), 1e-9);
  EXPECT_NEAR(s.defenders[2].y(), f.penalty_box_width / 2.0, 1e-9);
}

TEST_F(Cases, Case1HandCodedJudgesTheCorridorBlockedAndDribblesRight) {
  const Scenario s = load("case1");
  Simulator sim(initial_world(s), noiseless(), s.seed, s.time_limit_s);
  const Situation start = decide_here(sim, selectors_);
  EXPECT_EQ(start.action, core::Action::kDribble);
  EXPECT_LT(start.slot, 7) << "expected a dribble to the right";
  // ... although the corridor is passable: a clean shot scores.
  EXPECT_EQ(shot_outcome(sim), Outcome::kGoal);
}

TEST_F(Cases, Case1NoisyTrialsMostlyDribbleRightFirst) {
  const Scenario s = load("case1");
  int right = 0;
  const int trials = 20;
  for (int t = 0; t < trials; ++t) {
    Simulator sim(initial_world(s), SimConfig{}, trial_seed(s.seed, static_cast<std::uint32_t>(t)),
                  s.time_limit_s);
    const Situation start = decide_here(sim, selectors_);
    EXPECT_EQ(start.action, core::Action::kDribble) << "trial " << t;
    right += start.slot < 7 ? 1 : 0;
  }
  EXPECT_GE(right, trials * 3 / 4);
}

TEST_F(Cases, Case2DribblesLeftThenDribblesAgainWhereAShotWouldScore) {
  const Scenario s = load("case2");
  Simulator sim(initial_world(s), noiseless(), s.seed, s.time_limit_s);
  const Situation start = decide_here(sim, selectors_);
  EXPECT_EQ(start.action, core::Action::kDribble);
  EXPECT_GT(start.slot, 7) << "expected a dribble to the left";
  EXPECT_NE(shot_outcome(sim), Outcome::kGoal) << "a direct shot must not be possible at first";
  (void)dribble(sim, selectors_.fan(), start.slot);
  EXPECT_GT(sim.world().ball.y(), 0.3);
  const Situation second = decide_here(sim, selectors_);
  EXPECT_EQ(second.action, core::Action::kDribble) << "Algorithm 1 should still see it blocked";
  EXPECT_EQ(shot_outcome(sim), Outcome::kGoal) << "after one dribble left a shot is clear";
}

TEST_F(Cases, Case2DefenderOnTheLeftIsFartherAway) {
  const Scenario s = load("case2");
  double left = 0.0;
  double right = 0.0;
  for (const Vec2& d : s.defenders) {
    const double dist = (d - s.ball).norm();
    if (d.y() > 0.2) left = std::max(left, dist);
    if (d.y() < -0.2) right = std::max(right, dist);
  }
  EXPECT_GT(left, right + 0.2);
}

TEST_F(Cases, Case3IsSymmetricAndBlocked) {
  const Scenario s = load("case3");
  // Every defender has its mirror image about the x axis.
  for (const Vec2& d : s.defenders) {
    bool mirrored = false;
    for (const Vec2& e : s.defenders)
      mirrored = mirrored || (e - Vec2(d.x(), -d.y())).norm() < 1e-9;
    EXPECT_TRUE(mirrored) << d.transpose();
  }
  Simulator sim(initial_world(s), noiseless(), s.seed, s.time_limit_s);
  const Situation start = decide_here(sim, selectors_);
  EXPECT_EQ(start.action, core::Action::kDribble);
  EXPECT_NE(shot_outcome(sim), Outcome::kGoal);
  // The free space is mirror-symmetric, so Algorithm 2's tie goes to the right.
  for (int i = 0; i < 15; ++i) {
    EXPECT_NEAR(start.state.slot_dist[static_cast<std::size_t>(i)],
                start.state.slot_dist[static_cast<std::size_t>(14 - i)], 1e-3);
  }
  EXPECT_LT(start.slot, 7);
}

TEST_F(Cases, Case3NoisyTrialsGoBothWays) {
  const Scenario s = load("case3");
  int right = 0;
  int left = 0;
  for (int t = 0; t < 20; ++t) {
    Simulator sim(initial_world(s), SimConfig{}, trial_seed(s.seed, static_cast<std::uint32_t>(t)),
                  s.time_limit_s);
    const Situation start = decide_here(sim, selectors_);
    right += start.slot < 7 ? 1 : 0;
    left += start.slot > 7 ? 1 : 0;
  }
  EXPECT_GE(right, 3);
  EXPECT_GE(left, 3);
}

TEST_F(Cases, HandCodedTrialsFinishWithinTheLimit) {
  // Whole trials: most end in a goal, in minutes of simulated time as in Table I.
  for (const char* name : {"case1", "case2", "case3"}) {
    const Scenario s = load(name);
    int goals = 0;
    double total = 0.0;
    for (int t = 0; t < 10; ++t) {
      Simulator sim(initial_world(s), SimConfig{},
                    trial_seed(s.seed, static_cast<std::uint32_t>(t)), s.time_limit_s);
      play_hand_coded(sim, selectors_, kDefaultRayStep);
      EXPECT_TRUE(sim.finished());
      if (sim.outcome() == Outcome::kGoal) {
        ++goals;
        total += sim.world().time_s;
      }
    }
    EXPECT_GE(goals, 5) << name;
    if (goals > 0) {
      EXPECT_GT(total / goals, 60.0) << name;
      EXPECT_LT(total / goals, 300.0) << name;
    }
  }
}

}  // namespace
}  // namespace cdemo::sim
