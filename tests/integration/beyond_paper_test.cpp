// Issue 25: the beyond-paper configuration HA+CD+FM is the decision config of --config
// plus foul memory (it was the paper's defaults plus foul memory whatever --config
// said), and the teaching summary counts what a demonstration asked.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>

#include "cdemo/experiment/experiment.hpp"
#include "cdemo/experiment/tables.hpp"
#include "cdemo/formats/config_files.hpp"
#include "support/test_support.hpp"

namespace cdemo::experiment {
namespace {

core::DecisionConfig read_back(const test::TempDir& dir, const std::string& yaml) {
  const std::string path = dir.file("beyond_paper.yaml");
  std::ofstream(path) << yaml;
  auto loaded = formats::load_decision_config(path);
  EXPECT_TRUE(loaded) << (loaded ? "" : loaded.error().message) << "\n" << yaml;
  return loaded ? loaded.value() : core::DecisionConfig{};
}

TEST(BeyondPaper, KeepsTheDecisionConfigOfConfigAndTurnsOnFoulMemory) {
  test::TempDir dir;
  const std::string given = dir.file("given.yaml");
  std::ofstream(given) << "tau: 0.8\nk: 3.5\nslot_count: 11\n";
  const auto config = read_back(dir, beyond_paper_yaml(given));
  EXPECT_DOUBLE_EQ(config.tau, 0.8);
  EXPECT_DOUBLE_EQ(config.k, 3.5);
  EXPECT_EQ(config.slot_count, 11);
  EXPECT_TRUE(config.reuse.foul_memory);
}

TEST(BeyondPaper, WithoutConfigItIsThePapersRulePlusFoulMemory) {
  test::TempDir dir;
  const auto config = read_back(dir, beyond_paper_yaml(""));
  const core::DecisionConfig paper;
  EXPECT_DOUBLE_EQ(config.tau, paper.tau);
  EXPECT_EQ(config.slot_count, paper.slot_count);
  EXPECT_TRUE(config.reuse.foul_memory);
}

TEST(BeyondPaper, ABadConfigIsRefusedByName) {
  test::TempDir dir;
  const std::string bad = dir.file("bad.yaml");
  std::ofstream(bad) << "tau: 0.8\nno_such_key: 1\n";
  try {
    (void)beyond_paper_yaml(bad);
    FAIL() << "accepted an unknown key";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_key"), std::string::npos) << e.what();
  }
}

TEST(TeachingSummary, CountsQuestionsDecisionsAloneAndApprovals) {
  Cell demo;
  demo.scenario = "case";
  demo.mode = "ask";
  Trial a;
  a.time_s = 100.0;
  a.decisions = 6;
  a.teacher_answers = 3;
  a.deadline_fallbacks = 1;  // asked, not answered
  Trial b;
  b.time_s = 50.0;
  b.decisions = 2;
  b.teacher_answers = 2;
  demo.trials = {a, b};
  TeachingSummary s;
  add_demo_cell(s, demo);
  s.action_corrections = 2;
  s.direction_corrections = 1;
  EXPECT_EQ(s.trials, 2U);
  EXPECT_DOUBLE_EQ(s.simulated_s, 150.0);
  EXPECT_EQ(s.decisions, 8U);
  EXPECT_EQ(s.questions, 6U);
  EXPECT_EQ(s.alone, 2U);
  EXPECT_EQ(s.answers, 5U);
  EXPECT_EQ(s.corrections(), 3U);
  EXPECT_EQ(s.approvals(), 2U);
}

}  // namespace
}  // namespace cdemo::experiment
