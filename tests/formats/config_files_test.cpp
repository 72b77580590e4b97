#include "cdemo/formats/config_files.hpp"

#include <gtest/gtest.h>

#include <regex>

namespace cdemo::formats {
namespace {

// Without the ":line:column" after the file name (input_test.cpp checks positions).
std::string error_of(const std::string& text) {
  auto r = parse_decision_config(text, "decision.yaml");
  return r.ok()
             ? ""
             : std::regex_replace(r.error().message, std::regex("^([^:]+):[0-9]+:[0-9]+:"), "$1:");
}

TEST(DecisionConfigFile, EmptyFileKeepsThePaperDefaults) {
  auto r = parse_decision_config("", "decision.yaml");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.value().gamma, 0.5);
  EXPECT_EQ(r.value().k, 5.0);
  EXPECT_EQ(r.value().tau, 0.9);
  EXPECT_EQ(r.value().slot_count, 15);
}

TEST(DecisionConfigFile, ReadsEveryKey) {
  auto r = parse_decision_config(
      "gamma: 0.4\nk: 4\ntau: 0.8\nslot_count: 9\nmax_range_m: 3.5\n"
      "neighbour_weights: [0.2, 0.6, 0.2]\nexponent: linear\ngoal_slot_counting: once\n"
      "goal_slot_rule: middle_flagged\nslot_replay: goal_relative\n",
      "decision.yaml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  // Every key read, each checked (issue 26: gamma, k, tau and max_range_m were not).
  EXPECT_EQ(r.value().gamma, 0.4);
  EXPECT_EQ(r.value().k, 4.0);
  EXPECT_EQ(r.value().tau, 0.8);
  EXPECT_EQ(r.value().max_range_m, 3.5);
  EXPECT_EQ(r.value().neighbour_weights[0], 0.2);
  EXPECT_EQ(r.value().neighbour_weights[2], 0.2);
  EXPECT_EQ(r.value().slot_count, 9);
  EXPECT_EQ(r.value().exponent, core::SimilarityExponent::kLinear);
  EXPECT_EQ(r.value().goal_slot_counting, core::GoalSlotCounting::kOnce);
  EXPECT_EQ(r.value().goal_slot_rule, core::GoalSlotRule::kMiddleFlagged);
  EXPECT_EQ(r.value().slot_replay, core::SlotReplay::kGoalRelative);
  EXPECT_EQ(r.value().neighbour_weights[1], 0.6);
  // What we write we can read back.
  auto again = parse_decision_config(decision_config_to_yaml(r.value()), "again");
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again.value().tau, 0.8);
}

TEST(DecisionConfigFile, ErrorsNameFileAndKey) {
  EXPECT_EQ(error_of("gama: 0.5\n"), "decision.yaml: gama: unknown key");
  EXPECT_EQ(error_of("tau: high\n"), "decision.yaml: tau: must be a number, got 'high'");
  EXPECT_NE(error_of("tau: 1.5\n").find("decision.yaml: tau: must be in [0, 1]"),
            std::string::npos);
  EXPECT_EQ(error_of("exponent: cubic\n"),
            "decision.yaml: exponent: unknown value 'cubic' (expected squared, linear)");
  EXPECT_NE(error_of("[1, 2").find("decision.yaml: not valid YAML"), std::string::npos);
  EXPECT_EQ(load_decision_config("/nonexistent/x.yaml")
                .error()
                .message.rfind("/nonexistent/x.yaml: cannot open for reading", 0),
            0U);
}

}  // namespace
}  // namespace cdemo::formats
