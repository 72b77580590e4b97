#include "cdemo/agent/trial_runner.hpp"

#include <gtest/gtest.h>

#include <set>

#include "cdemo/agent/report.hpp"
#include "support/test_support.hpp"

namespace cdemo::agent {
namespace {

sim::Scenario load(const std::string& name) {
  auto s = sim::load_scenario(test::source_path("scenarios/" + name + ".yaml"));
  if (!s) throw std::runtime_error(s.error().message);
  return s.value();
}

TEST(TrialRunner, ATrialIsDeterministicForItsSeed) {
  core::DecisionConfig config;
  behavior::HandCodedDecisionMaker ha(config);
  RunnerConfig rc;
  TrialRunner a(load("case1"), rc, ha);
  TrialRunner b(load("case1"), rc, ha);
  const auto ra = a.run_trial(3);
  const auto rb = b.run_trial(3);
  EXPECT_EQ(ra.seed, rb.seed);
  EXPECT_EQ(ra.time_s, rb.time_s);
  EXPECT_EQ(ra.outcome, rb.outcome);
  EXPECT_EQ(ra.kicks, rb.kicks);
  ASSERT_EQ(ra.decision_log.size(), rb.decision_log.size());
  for (std::size_t i = 0; i < ra.decision_log.size(); ++i) {
    EXPECT_EQ(ra.decision_log[i].decision.final_choice, rb.decision_log[i].decision.final_choice);
    EXPECT_EQ(ra.decision_log[i].decision.hand_coded, rb.decision_log[i].decision.hand_coded);
  }
  // Request ids never repeat within one runner, across trials.
  std::set<std::uint64_t> ids;
  for (const auto& d : ra.decision_log) ids.insert(d.request_id);
  const auto next = a.run_trial(3);
  for (const auto& d : next.decision_log) EXPECT_TRUE(ids.insert(d.request_id).second);
  // Another trial index is another seed, and another run.
  const auto other = a.run_trial(4);
  EXPECT_NE(other.seed, ra.seed);
  EXPECT_NE(other.time_s, ra.time_s);
}

TEST(TrialRunner, HandCodedCase1DribblesAroundTheCentrePairInsteadOfShooting) {
  core::DecisionConfig config;
  behavior::HandCodedDecisionMaker ha(config);
  TrialRunner runner(load("case1"), {}, ha);
  int first_dribbles = 0;
  int right = 0;
  const int trials = 10;
  for (int t = 0; t < trials; ++t) {
    const auto r = runner.run_trial(static_cast<std::uint32_t>(t));
    ASSERT_FALSE(r.decision_log.empty());
    const auto& first = r.decision_log[0].decision;
    EXPECT_EQ(first.point, core::DecisionPoint::kAction);
    if (first.final_choice.action == core::Action::kDribble) {
      ++first_dribbles;
      ASSERT_GE(r.decision_log.size(), 2U);
      if (r.decision_log[1].decision.final_choice.slot < 7) ++right;  // slot 0 is the rightmost
    }
    EXPECT_GT(r.frames, 0);  // the robot saw through the rendered camera
  }
  // The paper: the corridor is judged too narrow; the robot mostly dribbles right.
  EXPECT_EQ(first_dribbles, trials);
  EXPECT_GE(right, trials / 2);
}

TEST(TrialRunner, SummaryCountsOnlyGoals) {
  std::vector<TrialRecord> records(3);
  records[0].outcome = sim::Outcome::kGoal;
  records[0].time_s = 100;
  records[1].outcome = sim::Outcome::kOut;
  records[1].time_s = 400;
  records[2].outcome = sim::Outcome::kGoal;
  records[2].time_s = 140;
  const auto s = summarize(records);
  EXPECT_EQ(s.goals, 2);
  EXPECT_DOUBLE_EQ(s.mean_s, 120.0);
  EXPECT_NEAR(s.std_s, 28.2843, 1e-3);
  EXPECT_EQ(table_cell(records[1]), "6:40 - out");
  records[1].fouls = 2;
  EXPECT_EQ(table_cell(records[1]), "6:40 - out (2 fouls)");
}

}  // namespace
}  // namespace cdemo::agent
