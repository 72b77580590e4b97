#include "cdemo/station/oracle_policy.hpp"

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
