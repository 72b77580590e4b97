// The perception error model (measured from the renderer and detectors) and the
// rollouts that play the robot's own FSM on it (robot_agent/model).
#include <gtest/gtest.h>

#include <cmath>

#include "cdemo/robot_model/measure.hpp"
#include "cdemo/robot_model/perception_model.hpp"
#include "cdemo/robot_model/robot_rollout.hpp"
#include "cdemo/sim/policy.hpp"
#include "cdemo/sim/scenario.hpp"
#include "support/test_support.hpp"

namespace cdemo::robot_model {
namespace {

sim::Scenario scenario(const std::string& name) {
  auto s = sim::load_scenario(test::source_path("scenarios/" + name + ".yaml"));
  EXPECT_TRUE(s.ok()) << s.error().message;
  return s.value();
}

// The truth at the robot's first decision of a scenario (truth-based approach).
sim::WorldState first_decision(const std::string& name) {
  sim::Simulator sim(sim::initial_world(scenario(name)), sim::SimConfig{}, 1, 600);
  EXPECT_TRUE(sim::prepare_decision(sim));
  return sim.world();
}

TEST(PerceptionModel, AFreshMeasurementAgreesWithTheMeasuredDefaults) {
  // The defaults were measured on this code's renderer and detectors; when either
  // changes, the model must be measured again (cdemo_perception_model --cpp).
  MeasureConfig config;
  config.scenarios = {scenario("case1"), scenario("case2"), scenario("case3")};
  config.ball_samples = 900;
  config.scans = 120;
  config.seed = 7;
  const auto fresh = measure_perception(config, {});
  const auto defaults = PerceptionErrorModel::measured_defaults();
  for (int c = 0; c < 2; ++c) {
    const auto& now = c == 0 ? fresh.model.ball.top : fresh.model.ball.bottom;
    const auto& then = c == 0 ? defaults.ball.top : defaults.ball.bottom;
    const auto& counts = c == 0 ? fresh.top_counts : fresh.bottom_counts;
    ASSERT_EQ(now.size(), then.size());
    for (std::size_t i = 0; i < now.size(); ++i) {
      if (counts[i].in_view < 40) continue;  // too few images to compare
      EXPECT_NEAR(now[i].detect_rate, then[i].detect_rate, 0.12)
          << (c == 0 ? "top" : "bottom") << " camera, bin up to " << then[i].max_distance_m;
      EXPECT_NEAR(now[i].distance_bias, then[i].distance_bias, 0.03);
    }
  }
  ASSERT_EQ(fresh.model.free_space.size(), defaults.free_space.size());
  for (std::size_t i = 0; i < defaults.free_space.size(); ++i) {
    if (fresh.free_space_counts[i] < 100) continue;
    const auto& a = fresh.model.free_space[i].error_quantiles_m;
    const auto& b = defaults.free_space[i].error_quantiles_m;
    EXPECT_NEAR(a[a.size() / 2], b[b.size() / 2], 0.1) << "median error, bin " << i;
  }
  // The model's states spread like the camera's: their similarity to the truth.
  for (double p : {0.25, 0.5, 0.75}) {
    EXPECT_NEAR(quantile_of_sorted(fresh.model_similarity, p),
                quantile_of_sorted(fresh.vision_similarity, p), 0.08)
        << "similarity quantile " << p;
  }
}

TEST(PerceptionModel, SeesTheBallOnlyWhereTheCameraLooks) {
  sim::WorldState world;
  world.attacker = sim::Pose2{0.0, 0.0, 0.0};
  world.ball = sim::Vec2(1.2, 0.1);
  sim::Simulator sim(world, sim::SimConfig{}, 1, 600);
  const auto model = PerceptionErrorModel::measured_defaults();
  ModelledBallPercepts percepts(sim, model, 3);
  int seen = 0;
  for (int i = 0; i < 50; ++i) {
    const auto p = percepts.detect({}, hardware::CameraId::kTop, 0.0, 0.35);
    if (!p) continue;
    ++seen;
    EXPECT_NEAR(p->position.x(), 1.2, 0.05);
    EXPECT_NEAR(p->position.y(), 0.1, 0.05);
  }
  EXPECT_GT(seen, 40);  // 99% at 1-1.5 m
  // Looking the other way, or with the bottom camera at the horizon: nothing.
  EXPECT_FALSE(percepts.detect({}, hardware::CameraId::kTop, 2.0, 0.35));
  EXPECT_FALSE(percepts.detect({}, hardware::CameraId::kBottom, 0.0, 0.35));
}

TEST(PerceptionModel, ARobotInBetweenHidesTheBall) {
  sim::WorldState world;
  world.attacker = sim::Pose2{0.0, 0.0, 0.0};
  world.ball = sim::Vec2(2.0, 0.0);
  world.defenders.push_back({sim::Vec2(1.0, 0.05)});
  EXPECT_TRUE(ball_hidden(world, world.attacker.position(), world.ball));
  world.defenders[0].position = sim::Vec2(1.0, 0.5);
  EXPECT_FALSE(ball_hidden(world, world.attacker.position(), world.ball));
  world.defenders[0].position = sim::Vec2(2.5, 0.0);  // beyond the ball
  EXPECT_FALSE(ball_hidden(world, world.attacker.position(), world.ball));
}

TEST(PerceptionModel, RefusesAnInvalidModelNamingTheField) {
  auto model = PerceptionErrorModel::measured_defaults();
  model.ball.top[2].detect_rate = 1.5;
  try {
    model.validate();
    FAIL() << "accepted a detection rate of 1.5";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "ball.top[2].detect_rate");
  }
}

TEST(RobotRollout, PlaysTheRobotsFsmToTheEndOfTheTrialDeterministically) {
  const sim::WorldState truth = first_decision("case2");
  const auto player = std::make_shared<RobotRolloutPlayer>(
      core::DecisionConfig{}, PerceptionErrorModel::measured_defaults());
  const sim::ActionEvaluator evaluator(sim::EvaluatorConfig{}, player);
  sim::RolloutSetting setting;
  setting.time_limit_s = 600.0;
  const core::Choice dribble{core::Action::kDribble, -1};
  const auto a = evaluator.evaluate(truth, core::DecisionPoint::kAction, dribble, 5, 12, setting);
  const auto b = evaluator.evaluate(truth, core::DecisionPoint::kAction, dribble, 5, 12, setting);
  EXPECT_EQ(a.costs, b.costs);
  EXPECT_GT(a.success_rate, 0.5);  // the hand-coded robot scores case 2 in 84%
  const auto c = evaluator.evaluate(truth, core::DecisionPoint::kAction, dribble, 6, 12, setting);
  EXPECT_NE(a.costs, c.costs);
}

TEST(RobotRollout, ForcesTheEvaluatedFirstChoice) {
  // Lined up 1.2 m before an open goal: a shot scores at once, a dribble to the far
  // right side first takes far longer. Playing the hand-coded choice both times
  // would give equal costs.
  sim::WorldState truth;
  truth.ball = sim::Vec2(1.5, 0.0);
  truth.ball_replacement = truth.ball;
  truth.attacker = sim::Pose2{1.3, 0.0, 0.0};
  const auto player = std::make_shared<RobotRolloutPlayer>(
      core::DecisionConfig{}, PerceptionErrorModel::measured_defaults());
  const sim::ActionEvaluator evaluator(sim::EvaluatorConfig{}, player);
  sim::RolloutSetting setting;
  setting.time_limit_s = 600.0;
  const auto shoot = evaluator.evaluate(truth, core::DecisionPoint::kAction,
                                        {core::Action::kShoot, -1}, 2, 10, setting);
  const auto right = evaluator.evaluate(truth, core::DecisionPoint::kDribbleDirection,
                                        {core::Action::kDribble, 0}, 2, 10, setting);
  EXPECT_GT(shoot.success_rate, 0.8);
  EXPECT_LT(shoot.mean_cost_s + 10.0, right.mean_cost_s);
}

}  // namespace
}  // namespace cdemo::robot_model
