#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <iterator>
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

// --trace (docs/formats.md, "Trace"): a line per FSM step with belief and truth, and per
// trial its outcome; a trial that cannot finish (the ball inside a ring of defenders)
// names its cause in the trace, the results JSON and the table.
TEST(RobotAgentCli, TheTraceOfAStuckTrialNamesItsCause) {
  test::TempDir dir;
  test::ChildProcess p(
      agent(),
      {"--scenario", test::source_path("tests/robot_agent/data/enclosed_ball.yaml"), "--trials",
       "2", "--mode", "ha", "--no-plot", "--trace", dir.file("trace.jsonl"), "--results",
       dir.file("results.json"), "--log-level", "warn", "--no-progress"},
      dir.file("run"));
  ASSERT_EQ(p.wait(120s), 0) << p.stderr_text();
  std::ifstream in(dir.file("trace.jsonl"));
  std::string line;
  int steps = 0;
  int trials = 0;
  bool saw_looks = false;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "step") {
      ++steps;
      for (const char* key :
           {"trial", "step", "t0", "t1", "state", "next", "transition", "head", "truth"}) {
        EXPECT_TRUE(j.contains(key)) << key << " missing in " << line;
      }
      EXPECT_TRUE(j["truth"].contains("ball") && j["truth"].contains("pose")) << line;
      if (j.contains("looks")) saw_looks = true;
      continue;
    }
    ASSERT_EQ(j["type"], "trial") << line;
    ++trials;
    EXPECT_EQ(j["outcome"], "timeout");
    EXPECT_EQ(j["decisions"], 0);
    ASSERT_TRUE(j.contains("cause")) << line;
    EXPECT_EQ(j["cause"].get<std::string>().rfind("stuck: no ball seen for", 0), 0U) << line;
  }
  EXPECT_EQ(trials, 2);
  EXPECT_GT(steps, 4);
  EXPECT_TRUE(saw_looks);
  std::ifstream results_file(dir.file("results.json"));
  const auto results = nlohmann::json::parse(results_file);
  EXPECT_EQ(results["summary"]["stuck"], 2);
  for (const auto& t : results["trials"]) {
    EXPECT_EQ(t["stuck_cause"].get<std::string>().rfind("stuck:", 0), 0U) << t.dump();
  }
}

// The trace is an output like the others (util/output_file.hpp): it never replaces a
// database.
TEST(RobotAgentCli, TheTraceNeverReplacesADatabase) {
  test::TempDir dir;
  const std::string db = dir.file("c.db");
  const std::string header("SQLite format 3\0rest of the database", 37);
  {
    std::ofstream out(db, std::ios::binary);
    out << header;
  }
  test::ChildProcess p(agent(),
                       {"--scenario", test::source_path("scenarios/case1.yaml"), "--trials", "1",
                        "--no-plot", "--trace", db, "--log-level", "warn", "--no-progress"},
                       dir.file("run"));
  EXPECT_EQ(p.wait(60s), 2) << p.stderr_text();
  EXPECT_NE(p.stderr_text().find("c.db"), std::string::npos) << p.stderr_text();
  std::ifstream in(db, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, header);
}

// --trace-keep failed writes the trials that did not score, and only those.
TEST(RobotAgentCli, TheTraceKeepsOnlyFailedTrialsWhenAsked) {
  test::TempDir dir;
  test::ChildProcess p(agent(),
                       {"--scenario", test::source_path("scenarios/case1.yaml"), "--trials", "6",
                        "--no-plot", "--json", "--trace", dir.file("trace.jsonl"), "--trace-keep",
                        "failed", "--log-level", "warn", "--no-progress"},
                       dir.file("run"));
  ASSERT_EQ(p.wait(120s), 0) << p.stderr_text();
  const auto results = nlohmann::json::parse(p.stdout_text());
  int failed = 0;
  for (const auto& t : results["trials"]) failed += t["outcome"] == "goal" ? 0 : 1;
  std::ifstream in(dir.file("trace.jsonl"));
  std::string line;
  int trials = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] != "trial") continue;
    ++trials;
    EXPECT_NE(j["outcome"], "goal") << line;
  }
  EXPECT_EQ(trials, failed);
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
