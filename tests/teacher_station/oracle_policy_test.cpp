#include "cdemo/oracle/oracle_policy.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "cdemo/core/free_space.hpp"

namespace cdemo::station {
namespace {

RequestView open_goal_request(core::Action proposal) {
  core::DecisionConfig config;
  RequestView r;
  r.robot_id = 1;
  r.request_id = 5;
  r.point = core::DecisionPoint::kAction;
  r.state = core::make_open_state(config, 0.0F, 1.2F);
  r.proposal = core::Choice{proposal, -1};
  r.mode = "demo";
  return r;
}

TruthView open_goal_truth() {
  TruthView t;
  t.robot_id = 1;
  t.request_id = 5;
  t.attacker_x = 1.6;
  t.attacker_y = 0.0;
  t.attacker_heading = 0.0;
  t.ball_x = 1.8;
  t.ball_y = 0.0;
  t.time_limit_s = 600.0;
  t.seed = 3;
  return t;
}

TEST(OraclePolicy, ShootsAtAnOpenGoalInFront) {
  OracleConfig config;
  config.rollouts = 6;
  OraclePolicy oracle(config);
  const auto truth = open_goal_truth();
  const auto start = std::chrono::steady_clock::now();
  auto revised = oracle.answer(open_goal_request(core::Action::kDribble), &truth);
  const auto took = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(revised.has_value());
  EXPECT_TRUE(revised->revise);
  EXPECT_EQ(revised->revised.action, core::Action::kShoot);
  auto approved = oracle.answer(open_goal_request(core::Action::kShoot), &truth);
  ASSERT_TRUE(approved.has_value());
  EXPECT_FALSE(approved->revise);
  std::cout << "oracle answer took " << std::chrono::duration<double, std::milli>(took).count()
            << " ms\n";
}

TEST(OraclePolicy, ApprovesWithoutTheTruthAndRejectsBadConfig) {
  OraclePolicy oracle(OracleConfig{});
  auto answer = oracle.answer(open_goal_request(core::Action::kDribble), nullptr);
  ASSERT_TRUE(answer.has_value());
  EXPECT_FALSE(answer->revise);
  EXPECT_TRUE(oracle.wants_truth());
  OracleConfig bad;
  bad.rollouts = 0;
  EXPECT_THROW(OraclePolicy{bad}, core::ConfigError);
}

TEST(OraclePolicy, SpendsItsBudgetThenApproves) {
  OracleConfig config;
  config.rollouts = 6;
  config.validation_rollouts = 40;
  config.max_revisions = 1;
  OraclePolicy oracle(config);
  auto truth = open_goal_truth();
  auto first = oracle.answer(open_goal_request(core::Action::kDribble), &truth);
  ASSERT_TRUE(first && first->revise);
  EXPECT_EQ(oracle.revisions(), 1);
  truth.elapsed_s = 30.0;  // another decision, the same mistake
  auto request = open_goal_request(core::Action::kDribble);
  request.request_id = 6;
  auto second = oracle.answer(request, &truth);
  ASSERT_TRUE(second.has_value());
  EXPECT_FALSE(second->revise) << oracle.last_verdict().reason;
  EXPECT_NE(oracle.last_verdict().reason.find("budget"), std::string::npos);
}

TEST(OraclePolicy, CorrectsOnlyAConfirmedClearGain) {
  OracleConfig config;
  config.rollouts = 6;
  config.validation_rollouts = 40;
  config.min_gain_s = 500.0;  // more than any shot can save
  OraclePolicy oracle(config);
  const auto truth = open_goal_truth();
  auto answer = oracle.answer(open_goal_request(core::Action::kDribble), &truth);
  ASSERT_TRUE(answer.has_value());
  EXPECT_FALSE(answer->revise) << oracle.last_verdict().reason;
  EXPECT_GT(oracle.last_verdict().gain_s, 0.0);  // shooting is better, but not by 500 s
  EXPECT_NE(oracle.last_verdict().reason.find("not a clear mistake"), std::string::npos);
}

TEST(OraclePolicy, KeepsToItsEarlierAnswerInTheSameSituation) {
  OracleConfig config;
  config.rollouts = 6;
  config.validation_rollouts = 40;
  config.consistency_tolerance_s = 1000.0;  // repeat it whatever it costs
  config.min_gain_s = 500.0;                // and never revise for a gain alone
  OraclePolicy oracle(config);
  auto truth = open_goal_truth();
  // Shooting at an open goal 1.2 m away is approved ...
  auto first = oracle.answer(open_goal_request(core::Action::kShoot), &truth);
  ASSERT_TRUE(first && !first->revise);
  // ... so when the robot, in the same place, proposes to dribble, the oracle says shoot
  // again, because of the earlier answer: no gain would pass min_gain_s.
  auto request = open_goal_request(core::Action::kDribble);
  request.request_id = 6;
  truth.elapsed_s = 0.5;
  auto again = oracle.answer(request, &truth);
  ASSERT_TRUE(again && again->revise) << oracle.last_verdict().reason;
  EXPECT_EQ(again->revised.action, core::Action::kShoot);
  EXPECT_NE(oracle.last_verdict().reason.find("keeps to its earlier answer"), std::string::npos)
      << oracle.last_verdict().reason;
}

TEST(PairedGain, MeanAndOneSidedLowerBound) {
  const std::vector<double> a{10, 12, 14, 16};
  const std::vector<double> b{9, 10, 11, 12};
  const auto g = paired_gain(a, b, 0.95);
  EXPECT_DOUBLE_EQ(g.mean, 2.5);
  // differences 1, 2, 3, 4: sd 1.291, t(0.95, 3) = 2.3534
  EXPECT_NEAR(g.lower, 2.5 - 2.3534 * 1.2910 / 2.0, 1e-3);
}

TEST(OraclePolicy, RebuildsTheWorldFromTheTruth) {
  auto truth = open_goal_truth();
  truth.defender_x = {2.2};
  truth.defender_y = {0.1};
  truth.elapsed_s = 12.0;
  const auto world = world_from_truth(truth);
  ASSERT_EQ(world.defenders.size(), 1U);
  EXPECT_DOUBLE_EQ(world.defenders[0].position.x(), 2.2);
  EXPECT_DOUBLE_EQ(world.ball.x(), 1.8);
  EXPECT_DOUBLE_EQ(world.time_s, 12.0);
}

}  // namespace
}  // namespace cdemo::station
