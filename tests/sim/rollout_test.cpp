#include "cdemo/sim/rollout.hpp"

#include <gtest/gtest.h>

#include "cdemo/sim/policy.hpp"
#include "cdemo/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace cdemo::sim {
namespace {

// The truth at the robot's first decision of a scenario (noiseless approach).
WorldState first_decision(const std::string& name) {
  const Result<Scenario> s = load_scenario(test::source_path("scenarios/" + name + ".yaml"));
  EXPECT_TRUE(s.ok()) << s.error().message;
  SimConfig c;
  c.noiseless = true;
  Simulator sim(initial_world(s.value()), c, 1, 600);
  EXPECT_TRUE(prepare_decision(sim));
  return sim.world();
}

const core::Choice kShoot{core::Action::kShoot, -1};
const core::Choice kDribble{core::Action::kDribble, -1};

TEST(Rollout, SameSeedSameEvaluation) {
  const ActionEvaluator evaluator{EvaluatorConfig{}};
  const WorldState truth = first_decision("case1");
  const Evaluation a = evaluator.evaluate(truth, core::DecisionPoint::kAction, kShoot, 9);
  const Evaluation b = evaluator.evaluate(truth, core::DecisionPoint::kAction, kShoot, 9);
  EXPECT_EQ(a.mean_cost_s, b.mean_cost_s);
  EXPECT_EQ(a.success_rate, b.success_rate);
  EXPECT_EQ(a.n, 20);
  const Evaluation c = evaluator.evaluate(truth, core::DecisionPoint::kAction, kShoot, 10);
  EXPECT_NE(a.mean_cost_s, c.mean_cost_s);
}

TEST(Rollout, OpenGoalShootingBeatsDribbling) {
  WorldState truth;
  truth.ball = Vec2(1.5, 0.0);
  truth.ball_replacement = truth.ball;
  truth.attacker = Pose2{1.3, 0.0, 0.0};
  const ActionEvaluator evaluator{EvaluatorConfig{}};
  const BestChoice best =
      evaluator.best_choice(truth, core::DecisionPoint::kAction,
                            evaluator.all_candidates(core::DecisionPoint::kAction), 3);
  EXPECT_EQ(best.choice, kShoot);
  ASSERT_EQ(best.evaluations.size(), 2U);
  EXPECT_GT(best.evaluations[0].success_rate, 0.8);
  EXPECT_LT(best.evaluations[0].mean_cost_s, best.evaluations[1].mean_cost_s);
  EXPECT_GT(best.evaluations[0].mean_goal_time_s, 0.0);
}

TEST(Rollout, OracleShootsThroughTheCase1Corridor) {
  // The paper's advice in case 1: take the direct shot between the two robots.
  const ActionEvaluator evaluator{EvaluatorConfig{}};
  const WorldState truth = first_decision("case1");
  const BestChoice best =
      evaluator.best_choice(truth, core::DecisionPoint::kAction, {kShoot, kDribble}, 11);
  EXPECT_EQ(best.choice, kShoot) << best.evaluations[0].mean_cost_s << " vs "
                                 << best.evaluations[1].mean_cost_s;
}

TEST(Rollout, OracleShootsAfterTheCase2DribbleLeft) {
  // The paper's advice in case 2: dribble left once, then shoot.
  const Result<Scenario> s = load_scenario(test::source_path("scenarios/case2.yaml"));
  ASSERT_TRUE(s.ok()) << s.error().message;
  SimConfig c;
  c.noiseless = true;
  Simulator sim(initial_world(s.value()), c, 1, 600);
  ASSERT_TRUE(prepare_decision(sim));
  const ActionEvaluator evaluator{EvaluatorConfig{}};
  const BestChoice first =
      evaluator.best_choice(sim.world(), core::DecisionPoint::kAction, {kShoot, kDribble}, 13);
  EXPECT_EQ(first.choice, kDribble);
  const core::HandCodedSelectors selectors(core::DecisionConfig{});
  const CycleResult left = decide_and_kick(sim, selectors, kDefaultRayStep);
  ASSERT_GT(left.slot, 7);
  ASSERT_TRUE(prepare_decision(sim));
  const BestChoice second =
      evaluator.best_choice(sim.world(), core::DecisionPoint::kAction, {kShoot, kDribble}, 13);
  EXPECT_EQ(second.choice, kShoot)
      << second.evaluations[0].mean_cost_s << " vs " << second.evaluations[1].mean_cost_s;
}

TEST(Rollout, DirectionsCoverTheFanAndRejectBadSlots) {
  EvaluatorConfig config;
  config.direction_rollouts = 3;
  const ActionEvaluator evaluator{config};
  const WorldState truth = first_decision("case2");
  const auto candidates = evaluator.all_candidates(core::DecisionPoint::kDribbleDirection);
  ASSERT_EQ(candidates.size(), 15U);
  const BestChoice best =
      evaluator.best_choice(truth, core::DecisionPoint::kDribbleDirection, candidates, 5);
  ASSERT_EQ(best.evaluations.size(), 15U);
  for (const Evaluation& e : best.evaluations) {
    EXPECT_EQ(e.n, 3);
    EXPECT_GE(e.success_rate, 0.0);
    // Fouls are charged on top of a failure.
    EXPECT_LE(e.mean_cost_s, evaluator.failure_cost_s() + 20 * config.foul_penalty_s);
    EXPECT_GE(e.mean_cost_s, e.success_rate > 0.0 ? 1.0 : evaluator.failure_cost_s());
  }
  EXPECT_THROW((void)evaluator.evaluate(truth, core::DecisionPoint::kDribbleDirection,
                                        core::Choice{core::Action::kDribble, 15}, 1),
               std::invalid_argument);
  EXPECT_THROW((void)evaluator.best_choice(truth, core::DecisionPoint::kAction, {}, 1),
               std::invalid_argument);
}

TEST(Rollout, ConfigValidateNamesTheKey) {
  EvaluatorConfig config;
  config.horizon_s = -1.0;
  try {
    ActionEvaluator evaluator(config);
    FAIL() << "expected ConfigError";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "horizon_s");
  }
  EvaluatorConfig nested;
  nested.sim.ball.time_step = 0.0;
  try {
    nested.validate();
    FAIL() << "expected ConfigError";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "ball.time_step");
  }
}

}  // namespace
}  // namespace cdemo::sim
