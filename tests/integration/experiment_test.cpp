// The main job, reduced: store, demonstration with the oracle, evaluation, all as
// separate processes over DDS.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::vector<std::string> experiment_args(const test::TempDir& dir, int domain, int demo, int eval) {
  return {"--cases",
          test::source_path("scenarios/case1.yaml"),
          test::source_path("scenarios/case2.yaml"),
          "--protocol",
          "fixed",
          "--no-beyond",
          "--demo-trials",
          std::to_string(demo),
          "--first-eval-trial",
          "1000",
          "--eval-trials",
          std::to_string(eval),
          "--rollouts",
          "6",
          "--results-dir",
          dir.file("results"),
          "--data-dir",
          dir.file("data"),
          "--domain",
          std::to_string(domain),
          "--no-progress",
          "--log-level",
          "warn"};
}

TEST(Experiment, ReducedRunPrintsACompleteTableAndLeavesNothingRunning) {
  test::TempDir dir;
  const int domain = test::unique_domain_id();
  test::ChildProcess run(test::binary("deploy/experiment/cdemo_experiment"),
                         experiment_args(dir, domain, 2, 6), dir.file("experiment"));
  ASSERT_EQ(run.wait(240s), 0) << run.stderr_text();
  const std::string out = run.stdout_text();

  // Table I: a row per shown trial, mean and std, every case and mode.
  EXPECT_NE(out.find("TABLE I"), std::string::npos) << out;
  for (const char* row : {"\n1 ", "\n5 ", "\nmean", "\nstd"}) {
    EXPECT_NE(out.find(row), std::string::npos) << row << "\n" << out;
  }
  // The intervals: a row per case and configuration in each of its tables (issue 27: in
  // columns as wide as their cells, so that they fit 80 columns).
  for (const char* line : {"\ncase1  HA      ", "\ncase1  HA+CD   ", "\ncase2  HA      ",
                           "\ncase2  HA+CD   ", "case1 HA+CD vs HA:"}) {
    EXPECT_NE(out.find(line), std::string::npos) << line << "\n" << out;
  }
  EXPECT_NE(out.find("Demonstration: 4 trials"), std::string::npos) << out;
  EXPECT_NE(out.find("time, fail = limit"), std::string::npos) << out;

  // Every trial is in the CSV and the summary.
  std::ifstream csv(dir.file("results") + "/trials.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 2 * 2 * 6);
  std::ifstream summary_file(dir.file("results") + "/experiment.json");
  const auto summary = nlohmann::json::parse(summary_file);
  ASSERT_EQ(summary["cells"].size(), 4U);
  for (const auto& cell : summary["cells"]) EXPECT_EQ(cell["n"], 6);
  for (const char* png : {"case1_ha.png", "case1_ha_cd.png", "case2_ha.png", "case2_ha_cd.png"}) {
    EXPECT_TRUE(fs::exists(dir.file("results") + "/" + png)) << png;
  }

  // The corrections it reports are the ones in the store's file.
  test::ChildProcess stats(test::binary("corrections_store/corrections_store"),
                           {"--db", dir.file("data") + "/corrections.db", "list", "--json"},
                           dir.file("list"));
  ASSERT_EQ(stats.wait(30s), 0) << stats.stderr_text();
  const auto listed = nlohmann::json::parse(stats.stdout_text());
  std::size_t action = 0;
  std::size_t direction = 0;
  for (const auto& c : listed["corrections"]) {
    // Approvals are listed too, and are not corrections (docs/store.md, "Approvals").
    if (!c["live"].get<bool>() || c.contains("kind")) continue;
    (c["point"] == "action" ? action : direction) += 1;
  }
  EXPECT_EQ(summary["corrections"]["action"].get<std::size_t>(), action);
  EXPECT_EQ(summary["corrections"]["dribble_direction"].get<std::size_t>(), direction);
  EXPECT_GT(action + direction, 0U) << "the oracle revised nothing";

  // Nothing is left running.
  EXPECT_EQ(test::processes_mentioning(dir.file("results")), 0);
  EXPECT_EQ(test::processes_mentioning("--domain " + std::to_string(domain)), 0);
}

// Two runs on one machine may draw the same domain (100 + pid % 100). Each run's
// processes share a partition of their own, so neither run's robots submit to the other
// run's store: each store holds exactly the revisions its own teacher gave.
TEST(Experiment, TwoRunsOnOneDomainKeepTheirCorrectionsApart) {
  test::TempDir first;
  test::TempDir second;
  const int domain = test::unique_domain_id();
  test::ChildProcess a(test::binary("deploy/experiment/cdemo_experiment"),
                       experiment_args(first, domain, 2, 2), first.file("experiment"));
  test::ChildProcess b(test::binary("deploy/experiment/cdemo_experiment"),
                       experiment_args(second, domain, 2, 2), second.file("experiment"));
  ASSERT_EQ(a.wait(240s), 0) << a.stderr_text();
  ASSERT_EQ(b.wait(240s), 0) << b.stderr_text();
  for (const auto* dir : {&first, &second}) {
    std::ifstream session(dir->file("results") + "/session.jsonl");
    int revised = 0;
    for (std::string line; std::getline(session, line);) {
      const auto record = nlohmann::json::parse(line);
      if (record.value("type", "") == "answer" && record.value("verdict", "") == "revise") {
        ++revised;
      }
    }
    test::ChildProcess list(test::binary("corrections_store/corrections_store"),
                            {"--db", dir->file("data") + "/corrections.db", "list", "--json"},
                            dir->file("list"));
    ASSERT_EQ(list.wait(30s), 0) << list.stderr_text();
    const auto listed = nlohmann::json::parse(list.stdout_text());
    std::size_t corrections = 0;  // approvals are kept too, as their own kind
    for (const auto& c : listed["corrections"]) corrections += c.contains("kind") ? 0 : 1;
    EXPECT_EQ(corrections, static_cast<std::size_t>(revised))
        << "a store holds corrections its own teacher did not give";
    EXPECT_GT(revised, 0);
  }
}

// The same reduced run with the store on a 3-member etcd cluster the launcher starts
// (issue 23): the usual tables, the corrections counted, and no etcd member left.
TEST(Experiment, ReducedRunWithTheStoreOnAnEtcdClusterItStarts) {
#ifndef CDEMO_HAVE_ETCD
  GTEST_SKIP() << "built without the etcd engine";
#else
  test::TempDir dir;
  const int domain = test::unique_domain_id();
  auto args = experiment_args(dir, domain, 2, 6);
  args.insert(args.end(), {"--store-backend", "etcd", "--etcd-members", "3"});
  test::ChildProcess run(test::binary("deploy/experiment/cdemo_experiment"), args,
                         dir.file("experiment"));
  ASSERT_EQ(run.wait(240s), 0) << run.stderr_text();
  const std::string out = run.stdout_text();
  EXPECT_NE(out.find("TABLE I"), std::string::npos) << out;
  EXPECT_NE(out.find("\ncase2  HA+CD   "), std::string::npos) << out;
  std::ifstream summary_file(dir.file("results") + "/experiment.json");
  const auto summary = nlohmann::json::parse(summary_file);
  ASSERT_EQ(summary["cells"].size(), 4U);
  EXPECT_GT(summary["corrections"]["action"].get<std::size_t>() +
                summary["corrections"]["dribble_direction"].get<std::size_t>(),
            0U)
      << "the oracle revised nothing";
  EXPECT_EQ(test::processes_mentioning(dir.file("data")), 0) << "an etcd member is left running";
  EXPECT_EQ(test::processes_mentioning("--domain " + std::to_string(domain)), 0);

  // --from-session on etcd too (issue 25: it was SQLite only): the session's corrections
  // are imported under the prefix of a new cluster and evaluated.
  auto replay = experiment_args(dir, domain + 1, 2, 6);
  for (std::size_t i = 0; i + 1 < replay.size(); ++i) {
    if (replay[i] == "--results-dir") replay[i + 1] = dir.file("replayed_results");
    if (replay[i] == "--data-dir") replay[i + 1] = dir.file("replayed_data");
  }
  replay.insert(replay.end(), {"--store-backend", "etcd", "--etcd-members", "1", "--from-session",
                               dir.file("results") + "/session.jsonl"});
  test::ChildProcess replayed(test::binary("deploy/experiment/cdemo_experiment"), replay,
                              dir.file("replayed"));
  ASSERT_EQ(replayed.wait(240s), 0) << replayed.stderr_text();
  std::ifstream replayed_file(dir.file("replayed_results") + "/experiment.json");
  const auto again = nlohmann::json::parse(replayed_file);
  EXPECT_EQ(again["corrections"]["action"], summary["corrections"]["action"]) << again.dump(1);
  EXPECT_EQ(again["corrections"]["dribble_direction"], summary["corrections"]["dribble_direction"]);
  EXPECT_EQ(again["cells"].size(), 4U);
  EXPECT_EQ(test::processes_mentioning(dir.file("replayed_data")), 0)
      << "an etcd member is left running";
#endif
}

// The direction of the paper's result on fixed seeds, from a short demonstration under
// the paper's protocol: on case 1, HA+CD reaches the goal sooner (failures counted at
// the limit) and fouls no more than HA. It fails when corrections are not reused.
TEST(Experiment, TeachingMakesCase1FasterWithoutMoreFouls) {
  test::TempDir dir;
  const int domain = test::unique_domain_id() + 2;
  test::ChildProcess run(test::binary("deploy/experiment/cdemo_experiment"),
                         {"--cases",
                          test::source_path("scenarios/case1.yaml"),
                          "--protocol",
                          "paper",
                          "--demo-budget-s",
                          "300",
                          "--demo-trials",
                          "20",
                          "--eval-trials",
                          "40",
                          "--first-eval-trial",
                          "2000",
                          "--no-beyond",
                          "--results-dir",
                          dir.file("results"),
                          "--data-dir",
                          dir.file("data"),
                          "--domain",
                          std::to_string(domain),
                          "--no-progress",
                          "--log-level",
                          "warn"},
                         dir.file("experiment"));
  ASSERT_EQ(run.wait(240s), 0) << run.stderr_text();
  std::ifstream summary_file(dir.file("results") + "/experiment.json");
  const auto summary = nlohmann::json::parse(summary_file);
  ASSERT_EQ(summary["cells"].size(), 2U);
  const auto& ha = summary["cells"][0];
  const auto& cd = summary["cells"][1];
  ASSERT_EQ(ha["config"], "HA");
  ASSERT_EQ(cd["config"], "HA+CD");
  const double ha_time = ha["time_failures_at_limit_s"]["mean"];
  const double cd_time = cd["time_failures_at_limit_s"]["mean"];
  EXPECT_LT(cd_time, ha_time) << run.stdout_text();
  EXPECT_EQ(cd["verdict"]["verdict"], "BETTER") << run.stdout_text();
  EXPECT_FALSE(cd["verdict"]["fouls_significantly_higher"].get<bool>()) << run.stdout_text();
  EXPECT_LE(summary["corrections"]["action"].get<int>() +
                summary["corrections"]["dribble_direction"].get<int>(),
            100);
  EXPECT_LE(summary["demonstration"]["simulated_s"].get<double>(), 300.0 + 1e-6);
}

TEST(Experiment, RefusesEvaluationSeedsThatReplayTheDemonstration) {
  test::TempDir dir;
  test::ChildProcess run(test::binary("deploy/experiment/cdemo_experiment"),
                         {"--cases", test::source_path("scenarios/case1.yaml"), "--demo-trials",
                          "40", "--first-eval-trial", "10", "--results-dir", dir.file("results"),
                          "--data-dir", dir.file("data"), "--no-progress"},
                         dir.file("experiment"));
  EXPECT_NE(run.wait(30s), 0);
  EXPECT_NE(run.stderr_text().find("would reuse demonstration seeds"), std::string::npos)
      << run.stderr_text();
}

TEST(Experiment, CtrlCStopsEveryProcess) {
  test::TempDir dir;
  const int domain = test::unique_domain_id() + 1;
  test::ChildProcess run(test::binary("deploy/experiment/cdemo_experiment"),
                         experiment_args(dir, domain, 2, 100000), dir.file("experiment"));
  // Wait until this run's evaluation robots run (their results go under this run's
  // folder: another test's robots must not count), then interrupt as a user would.
  const std::string eval_results = dir.file("results") + "/eval_";
  ASSERT_TRUE(test::wait_until(
      [&] { return test::processes_mentioning(eval_results) > 0 || !run.running(); }, 120s));
  ASSERT_TRUE(run.running()) << run.stderr_text();
  const int status = run.stop(SIGINT, 30s);
  EXPECT_EQ(status, 130) << run.stderr_text();
  EXPECT_TRUE(
      test::wait_until([&] { return test::processes_mentioning(dir.file("results")) == 0; }, 10s));
  EXPECT_EQ(test::processes_mentioning("--domain " + std::to_string(domain)), 0);
}

}  // namespace
}  // namespace cdemo
