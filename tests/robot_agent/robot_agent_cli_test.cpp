#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cdemo/agent/trial_runner.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

std::string agent() { return test::binary("robot_agent/app/robot_agent"); }

TEST(RobotAgentCli, HelpListsTheOptions) {
  test::TempDir dir;
  test::ChildProcess p(agent(), {"--help"}, dir.file("help"));
  ASSERT_EQ(p.wait(10s), 0);
  const auto out = p.stdout_text();
  for (const char* option : {"--scenario", "--trials", "--mode", "--json", "--domain"}) {
    EXPECT_NE(out.find(option), std::string::npos) << option;
  }
}

TEST(RobotAgentCli, RunsHeadlessTrialsAndPrintsJsonAndAPicture) {
  test::TempDir dir;
  test::ChildProcess p(
      agent(),
      {"--scenario", test::source_path("scenarios/case2.yaml"), "--trials", "3", "--mode", "ha",
       "--json", "--plot", dir.file("case2.png"), "--log-level", "warn"},
      dir.file("run"));
  ASSERT_EQ(p.wait(60s), 0) << p.stderr_text();
  const auto j = nlohmann::json::parse(p.stdout_text());
  EXPECT_EQ(j["scenario"], "case2");
  EXPECT_EQ(j["mode"], "ha");
  ASSERT_EQ(j["trials"].size(), 3U);
  for (const auto& t : j["trials"]) {
    EXPECT_GT(t["time_s"].get<double>(), 0.0);
    EXPECT_GT(t["decisions"].get<int>(), 0);
    EXPECT_EQ(t["corrections_used"], 0);
  }
  EXPECT_GT(std::filesystem::file_size(dir.file("case2.png")), 10000U);
}

TEST(RobotAgentCli, BadInputIsRefusedWithTheReason) {
  test::TempDir dir;
  {
    std::ofstream bad(dir.file("bad.yaml"));
    bad << "name: bad\nattacker: {x: -0.6, y: 0.0, heading: 0.0}\nball: {x: 0, y: 0}\n"
           "defenders: []\ntime_limit: soon\nseed: 1\n";
  }
  test::ChildProcess scenario(agent(), {"--scenario", dir.file("bad.yaml")}, dir.file("bad"));
  EXPECT_EQ(scenario.wait(10s), 2);
  EXPECT_NE(scenario.stderr_text().find("bad.yaml"), std::string::npos) << scenario.stderr_text();
  EXPECT_NE(scenario.stderr_text().find("time_limit"), std::string::npos);

  test::ChildProcess mode(
      agent(), {"--scenario", test::source_path("scenarios/case1.yaml"), "--mode", "telepathy"},
      dir.file("mode"));
  EXPECT_EQ(mode.wait(10s), 2);
  EXPECT_NE(mode.stderr_text().find("--mode must be ha, ha+cd, demo or ask"), std::string::npos);

  test::ChildProcess trials(
      agent(), {"--scenario", test::source_path("scenarios/case1.yaml"), "--trials", "many"},
      dir.file("trials"));
  EXPECT_NE(trials.wait(10s), 0);
}

TEST(RobotAgentCli, OfflineCorrectionsChangeTheDecisions) {
  // The state of case 1's first decision, as the robot saw it, corrected to "shoot".
  auto scenario = sim::load_scenario(test::source_path("scenarios/case1.yaml"));
  ASSERT_TRUE(scenario.ok());
  core::DecisionConfig config;
  behavior::HandCodedDecisionMaker ha(config);
  agent::TrialRunner runner(scenario.value(), {}, ha);
  const auto record = runner.run_trial(0);
  ASSERT_FALSE(record.decision_log.empty());
  ASSERT_EQ(record.decision_log[0].decision.final_choice.action, core::Action::kDribble);
  test::TempDir dir;
  formats::CorrectionsFile file;
  core::Correction c;
  c.id = 1;
  c.point = core::DecisionPoint::kAction;
  c.choice = {core::Action::kShoot, -1};
  // Observe the same trial's first state again through a recording decision maker.
  struct Recorder : behavior::DecisionMaker {
    std::vector<core::ObservedState> states;
    core::HandCodedSelectors selectors{core::DecisionConfig{}};
    core::Decision decide(const behavior::DecisionContext& ctx) override {
      states.push_back(ctx.state);
      core::CorrectiveDecider d{core::DecisionConfig{}};
      return d.decide(ctx.point, ctx.state, nullptr);
    }
  } recorder;
  agent::TrialRunner again(scenario.value(), {}, recorder);
  (void)again.run_trial(0);
  ASSERT_FALSE(recorder.states.empty());
  c.state = recorder.states[0];
  file.corrections.push_back(c);
  ASSERT_TRUE(formats::write_corrections_file(dir.file("c.json"), file).ok());

  test::ChildProcess p(
      agent(),
      {"--scenario", test::source_path("scenarios/case1.yaml"), "--trials", "1", "--mode", "ha+cd",
       "--corrections", dir.file("c.json"), "--json", "--no-plot", "--log-level", "warn"},
      dir.file("hacd"));
  ASSERT_EQ(p.wait(30s), 0) << p.stderr_text();
  const auto j = nlohmann::json::parse(p.stdout_text());
  EXPECT_GE(j["trials"][0]["corrections_used"].get<int>(), 1);
}

TEST(RobotAgentCli, StopsCleanlyOnSigterm) {
  test::TempDir dir;
  test::ChildProcess p(
      agent(),
      {"--scenario", test::source_path("scenarios/case3.yaml"), "--trials", "100000", "--mode",
       "ha", "--no-plot", "--no-progress", "--log-level", "info"},
      dir.file("long"));
  // Once it logs its run, its signal handler is in place (a fixed sleep was too short
  // on a loaded machine: SIGTERM came first and killed it, exit 143).
  ASSERT_TRUE(
      test::wait_until([&] { return p.stderr_text().find("trials of") != std::string::npos; }, 30s))
      << p.stderr_text();
  const int status = p.stop(SIGTERM, 10s);
  EXPECT_EQ(status, 130) << p.stderr_text();
  EXPECT_NE(p.stdout_text().find("mean"), std::string::npos);  // results so far are printed
}

}  // namespace
}  // namespace cdemo
