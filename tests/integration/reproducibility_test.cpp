// Issue 25: the same command, code and seeds give the same corrections in the same
// order and a byte-identical trials.csv, whatever the machine's load and --jobs.
// Against a build whose teacher answers in arrival order (today's main before issue
// 25, or --answer-order arrival: CDEMO_REPRO_ANSWER_ORDER=arrival) it fails.
#include <gtest/gtest.h>

#include <cstdlib>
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

// Another build to test (e.g. main's), else this one.
std::string bin_dir() {
  const char* other = std::getenv("CDEMO_REPRO_BIN_DIR");
  return other != nullptr && *other != '\0' ? std::string(other) : test::binary("");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct JobRun {
  std::string results;
  std::string data;
};

// The reduced job: three demo robots (so that answers can interleave), one teacher.
JobRun run_job(const test::TempDir& dir, const std::string& name, int domain, int jobs) {
  JobRun run{dir.file(name + "_results"), dir.file(name + "_data")};
  std::vector<std::string> args{"--cases",
                                test::source_path("scenarios/case1.yaml"),
                                test::source_path("scenarios/case2.yaml"),
                                test::source_path("scenarios/case3.yaml"),
                                "--protocol",
                                "fixed",
                                "--no-beyond",
                                "--demo-trials",
                                "2",
                                "--first-eval-trial",
                                "1000",
                                "--eval-trials",
                                "6",
                                "--rollouts",
                                "6",
                                "--validation-rollouts",
                                "24",
                                "--jobs",
                                std::to_string(jobs),
                                "--results-dir",
                                run.results,
                                "--data-dir",
                                run.data,
                                "--domain",
                                std::to_string(domain),
                                "--bin-dir",
                                bin_dir(),
                                "--no-progress",
                                "--log-level",
                                "warn"};
  if (const char* order = std::getenv("CDEMO_REPRO_ANSWER_ORDER"); order != nullptr) {
    args.insert(args.end(), {"--answer-order", order});
  }
  test::ChildProcess job(bin_dir() + "/deploy/experiment/cdemo_experiment", args,
                         dir.file(name + "_experiment"));
  EXPECT_EQ(job.wait(400s), 0) << job.stderr_text();
  return run;
}

// The store's corrections, without what only the wall clock or chance decides: each
// correction's created_ns and the database's random identity.
nlohmann::json exported(const test::TempDir& dir, const JobRun& run, const std::string& name) {
  const std::string file = dir.file(name + "_export.json");
  test::ChildProcess exporter(
      bin_dir() + "/corrections_store/corrections_store",
      {"--db", run.data + "/corrections.db", "--log-level", "warn", "export", file},
      dir.file(name + "_export"));
  EXPECT_EQ(exporter.wait(60s), 0) << exporter.stderr_text();
  std::ifstream in(file);
  auto json = nlohmann::json::parse(in);
  json.erase("store_uuid");
  for (auto& c : json["corrections"]) c.erase("created_ns");
  return json;
}

// Two busy loops (this machine's cores), bounded by `timeout` and stopped with the test.
std::vector<std::unique_ptr<test::ChildProcess>> cpu_load(const test::TempDir& dir) {
  std::vector<std::unique_ptr<test::ChildProcess>> load;
  for (int i = 0; i < 2; ++i) {
    load.push_back(std::make_unique<test::ChildProcess>(
        "/usr/bin/timeout", std::vector<std::string>{"600", "/bin/sh", "-c", "while :; do :; done"},
        dir.file("load" + std::to_string(i))));
  }
  return load;
}

TEST(Reproducibility, SameSeedsGiveTheSameCorrectionsAndTrialsWhateverTheLoadAndJobs) {
  test::TempDir dir;
  const int domain = test::unique_domain_id();
  const JobRun quiet = run_job(dir, "quiet", domain, 1);
  JobRun loaded;
  {
    auto load = cpu_load(dir);
    loaded = run_job(dir, "loaded", domain + 1, 2);
    for (auto& busy : load) (void)busy->terminate(2s);
  }
  const auto a = exported(dir, quiet, "quiet");
  const auto b = exported(dir, loaded, "loaded");
  ASSERT_GT(a["corrections"].size(), 0U) << "the oracle revised nothing: nothing to compare";
  EXPECT_EQ(a.dump(1), b.dump(1));
  const std::string csv_a = read_text(quiet.results + "/trials.csv");
  const std::string csv_b = read_text(loaded.results + "/trials.csv");
  ASSERT_FALSE(csv_a.empty());
  EXPECT_EQ(csv_a, csv_b);
  EXPECT_EQ(test::processes_mentioning(dir.path().string()), 0);
}

}  // namespace
}  // namespace cdemo
