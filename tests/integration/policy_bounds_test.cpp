// cdemo_policy_bounds' library: the fixed policies it plays and the coverage it reports
// (docs/results.md, "What teaching can achieve").
#include "cdemo/experiment/policy_bounds.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "support/test_support.hpp"

namespace cdemo::experiment {
namespace {

sim::Scenario load(const std::string& name) {
  auto r = sim::load_scenario(test::source_path("scenarios/" + name + ".yaml"));
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? r.value() : sim::Scenario{};
}

const PolicyFigure& figure(const PolicyBounds& bounds, const std::string& policy) {
  const auto it = std::find_if(bounds.policies.begin(), bounds.policies.end(),
                               [&](const PolicyFigure& f) { return f.policy == policy; });
  if (it == bounds.policies.end()) throw std::out_of_range("no policy " + policy);
  return *it;
}

PolicyBoundsConfig small() {
  PolicyBoundsConfig c;
  c.trials = 60;
  c.stored_counts = {3, 9};
  return c;
}

TEST(PolicyBounds, PlaysEveryFirstChoiceAndIsAFunctionOfItsSeeds) {
  const auto scenario = load("case2");
  const auto a = compute_policy_bounds(scenario, small(), nullptr, nullptr);
  const auto b = compute_policy_bounds(scenario, small(), nullptr, nullptr);
  ASSERT_EQ(a.policies.size(), 3U + 2U * 15U);  // HA, shoot, HA+clear shots, 2 per slot
  EXPECT_EQ(a.policies.front().policy, "HA");
  for (std::size_t i = 0; i < a.policies.size(); ++i) {
    EXPECT_EQ(a.policies[i].mean_cost_s, b.policies[i].mean_cost_s) << a.policies[i].policy;
    EXPECT_EQ(a.policies[i].trials, 60);
    EXPECT_GE(a.policies[i].success, 0.0);
    EXPECT_LE(a.policies[i].success, 1.0);
  }
  EXPECT_GE(a.best_first_slot, 0);
  EXPECT_GT(a.states_after_first, 9);
  ASSERT_EQ(a.coverage.size(), 2U);
  for (const auto& c : a.coverage) {
    EXPECT_GE(c.covered, 0.0);
    EXPECT_LE(c.covered, 1.0);
  }
}

// The paper's case 1 (Section V): shooting at once beats the hand-coded dribble, and
// taking every clear shot beats never taking one. A policy that played the wrong first
// kick, or a clear-shot test that never fired, would fail this.
TEST(PolicyBounds, Case1ShootingFirstBeatsTheHandCodedDribble) {
  PolicyBoundsConfig config = small();
  config.trials = 120;
  const auto bounds = compute_policy_bounds(load("case1"), config, nullptr, nullptr);
  const auto& ha = figure(bounds, "HA");
  const auto& shoot = figure(bounds, "shoot, then HA");
  EXPECT_LT(shoot.mean_cost_s + shoot.half_width_s, ha.mean_cost_s - ha.half_width_s);
  EXPECT_LT(figure(bounds, "HA, then every clear shot").mean_cost_s, ha.mean_cost_s);
}

TEST(PolicyBounds, RefusesBadSettingsByName) {
  const auto scenario = load("case2");
  PolicyBoundsConfig config = small();
  config.trials = 1;
  try {
    (void)compute_policy_bounds(scenario, config, nullptr, nullptr);
    FAIL() << "accepted trials = 1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trials"), std::string::npos) << e.what();
  }
  config = small();
  config.stored_counts = {0};
  EXPECT_THROW((void)compute_policy_bounds(scenario, config, nullptr, nullptr),
               std::invalid_argument);
}

TEST(PolicyBounds, StopsBetweenPoliciesWhenAsked) {
  int calls = 0;
  const auto bounds = compute_policy_bounds(
      load("case2"), small(), [&] { return ++calls > 2; }, nullptr);
  EXPECT_EQ(bounds.policies.size(), 2U);
  EXPECT_TRUE(bounds.coverage.empty());
}

}  // namespace
}  // namespace cdemo::experiment
