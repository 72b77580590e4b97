// Issue 25: ask mode in the paper's protocol. A reduced ask-mode demonstration (the
// robots ask only where their stored corrections are not decisive) reports what it
// asked and taught, is reproduced by construction whatever --jobs and the load (two
// runs give equal stores and a byte-identical trials.csv, although the robots decide
// alone between their questions), and its session file rebuilds its store with
// --from-session.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> job_args(const test::TempDir& dir, const std::string& name, int domain,
                                  int jobs) {
  return {"--cases",
          test::source_path("scenarios/case1.yaml"),
          test::source_path("scenarios/case3.yaml"),
          "--demo-mode",
          "ask",
          "--protocol",
          "fixed",
          "--no-beyond",
          "--demo-trials",
          "5",
          "--first-eval-trial",
          "1000",
          "--eval-trials",
          "3",
          "--rollouts",
          "6",
          "--validation-rollouts",
          "24",
          "--jobs",
          std::to_string(jobs),
          "--results-dir",
          dir.file(name + "_results"),
          "--data-dir",
          dir.file(name + "_data"),
          "--domain",
          std::to_string(domain),
          "--no-progress",
          "--log-level",
          "warn"};
}

void run_job(const test::TempDir& dir, const std::string& name, std::vector<std::string> args) {
  test::ChildProcess job(test::binary("deploy/experiment/cdemo_experiment"), std::move(args),
                         dir.file(name + "_experiment"));
  ASSERT_EQ(job.wait(300s), 0) << job.stderr_text();
}

// The store's corrections without what the wall clock or chance decides (created_ns,
// the database's identity); with `keep_revisions` false also without the revisions (an
// import commits in batches).
nlohmann::json exported(const test::TempDir& dir, const std::string& name, bool keep_revisions) {
  const std::string file = dir.file(name + "_export.json");
  test::ChildProcess exporter(
      test::binary("corrections_store/corrections_store"),
      {"--db", dir.file(name + "_data") + "/corrections.db", "--log-level", "warn", "export", file},
      dir.file(name + "_export"));
  EXPECT_EQ(exporter.wait(60s), 0) << exporter.stderr_text();
  std::ifstream in(file);
  auto json = nlohmann::json::parse(in)["corrections"];
  for (auto& c : json) {
    c.erase("created_ns");
    if (!keep_revisions) c.erase("revision");
  }
  return json;
}

nlohmann::json summary_of(const test::TempDir& dir, const std::string& name) {
  std::ifstream in(dir.file(name + "_results") + "/experiment.json");
  return nlohmann::json::parse(in);
}

std::map<std::string, int> record_counts(const std::string& session, std::string& modes) {
  std::map<std::string, int> count;
  std::ifstream in(session);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const auto r = nlohmann::json::parse(line);
    ++count[r["type"].get<std::string>()];
    if (r["type"] == "request" && modes.find(r["mode"].get<std::string>()) == std::string::npos) {
      modes += r["mode"].get<std::string>() + " ";
    }
  }
  return count;
}

// Two busy loops (this machine's cores), bounded and stopped with the test.
std::vector<std::unique_ptr<test::ChildProcess>> cpu_load(const test::TempDir& dir) {
  std::vector<std::unique_ptr<test::ChildProcess>> load;
  for (int i = 0; i < 2; ++i) {
    load.push_back(std::make_unique<test::ChildProcess>(
        "/usr/bin/timeout", std::vector<std::string>{"300", "/bin/sh", "-c", "while :; do :; done"},
        dir.file("load" + std::to_string(i))));
  }
  return load;
}

TEST(AskMode, ReportsItsQuestionsIsReproducedAndItsSessionRebuildsItsStore) {
  test::TempDir dir;
  const int domain = test::unique_domain_id();
  run_job(dir, "quiet", job_args(dir, "quiet", domain, 1));
  {
    auto load = cpu_load(dir);
    run_job(dir, "loaded", job_args(dir, "loaded", domain + 1, 2));
    for (auto& busy : load) (void)busy->terminate(2s);
  }

  // The report: one ask-mode teaching, what it asked, decided alone and taught.
  const auto summary = summary_of(dir, "quiet");
  ASSERT_EQ(summary["teachings"].size(), 1U) << summary.dump(1);
  const auto& taught = summary["teachings"][0];
  EXPECT_EQ(taught["mode"], "ask");
  EXPECT_EQ(summary["rerun"]["options"]["demo_mode"], "ask");
  const int decisions = taught["decisions"].get<int>();
  const int questions = taught["questions"].get<int>();
  const int alone = taught["decided_alone"].get<int>();
  EXPECT_GT(questions, 0);
  EXPECT_GT(alone, 0) << "no decision taken alone: this is demo mode, not ask mode";
  EXPECT_EQ(questions + alone, decisions);
  EXPECT_EQ(taught["answers"].get<int>(), questions) << "a question fell back at its deadline";
  const auto store = exported(dir, "quiet", true);
  ASSERT_GT(store.size(), 0U) << "the oracle revised nothing: nothing to compare";
  // The store keeps the approvals too, as their own kind (docs/store.md, "Approvals").
  int stored_corrections = 0;
  int stored_approvals = 0;
  for (const auto& c : store) {
    (c.value("kind", "correction") == "approval" ? stored_approvals : stored_corrections) += 1;
  }
  EXPECT_EQ(taught["corrections"].get<int>(), stored_corrections);
  EXPECT_EQ(taught["approvals"].get<int>(), questions - stored_corrections);
  EXPECT_EQ(taught["approvals"].get<int>(), stored_approvals);
  for (const char* c : {"case1", "case3"}) {
    EXPECT_TRUE(taught["verdicts"].contains(c)) << taught.dump(1);
  }
  EXPECT_TRUE(summary["rerun"]["reproducible_by_construction"].get<bool>());

  // Reproduced: the same corrections in the same revisions, the same trials, the same
  // questions, whatever --jobs and the load.
  EXPECT_EQ(store.dump(1), exported(dir, "loaded", true).dump(1));
  const std::string csv = read_text(dir.file("quiet_results") + "/trials.csv");
  ASSERT_FALSE(csv.empty());
  EXPECT_EQ(csv, read_text(dir.file("loaded_results") + "/trials.csv"));
  EXPECT_EQ(taught.dump(1), summary_of(dir, "loaded")["teachings"][0].dump(1));

  // The session holds the questions (in ask mode) and their answers, and rebuilds the
  // store without a teacher.
  const std::string session = dir.file("quiet_results") + "/session.jsonl";
  std::string modes;
  auto count = record_counts(session, modes);
  EXPECT_EQ(modes, "ask ");
  EXPECT_EQ(count["request"], questions);
  EXPECT_EQ(count["answer"], questions);
  auto args = job_args(dir, "replayed", domain + 2, 2);
  args.insert(args.end(), {"--from-session", session});
  run_job(dir, "replayed", args);
  EXPECT_EQ(exported(dir, "quiet", false).dump(1), exported(dir, "replayed", false).dump(1));
  EXPECT_EQ(test::processes_mentioning(dir.path().string()), 0);
}

}  // namespace
}  // namespace cdemo
