// Issue 25: a demonstration is recorded as a session file; --from-session evaluates
// what it taught without a teacher, rebuilding the same corrections as the session's
// store; cdemo_replay --session re-decides its requests under another config.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::vector<std::string> job_args(const test::TempDir& dir, const std::string& name, int domain) {
  return {"--cases",
          test::source_path("scenarios/case1.yaml"),
          test::source_path("scenarios/case3.yaml"),
          "--protocol",
          "fixed",
          "--no-beyond",
          "--demo-trials",
          "2",
          "--first-eval-trial",
          "1000",
          "--eval-trials",
          "3",
          "--rollouts",
          "6",
          "--validation-rollouts",
          "24",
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

// The corrections as a set: what each one is, not when or in which revision the store
// committed it (an import commits in batches).
nlohmann::json corrections_of(const test::TempDir& dir, const std::string& name) {
  const std::string file = dir.file(name + "_export.json");
  test::ChildProcess exporter(
      test::binary("corrections_store/corrections_store"),
      {"--db", dir.file(name + "_data") + "/corrections.db", "--log-level", "warn", "export", file},
      dir.file(name + "_export"));
  EXPECT_EQ(exporter.wait(60s), 0) << exporter.stderr_text();
  std::ifstream in(file);
  auto json = nlohmann::json::parse(in)["corrections"];
  for (auto& c : json) {
    for (const char* key : {"created_ns", "revision"}) c.erase(key);
  }
  return json;
}

std::vector<nlohmann::json> lines_of(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(nlohmann::json::parse(line));
  }
  return out;
}

TEST(Session, FromSessionRebuildsTheSessionsCorrectionsAndReplayListsChangedAnswers) {
  test::TempDir dir;
  const int domain = test::unique_domain_id();
  test::ChildProcess taught(test::binary("deploy/experiment/cdemo_experiment"),
                            job_args(dir, "taught", domain), dir.file("taught"));
  ASSERT_EQ(taught.wait(300s), 0) << taught.stderr_text();
  const std::string session = dir.file("taught_results") + "/session.jsonl";
  ASSERT_TRUE(fs::exists(session));

  // The file: a header, requests, answers with their times, trials, truths, an end.
  const auto records = lines_of(session);
  ASSERT_FALSE(records.empty());
  EXPECT_EQ(records.front()["type"], "header");
  EXPECT_EQ(records.front()["format"], "cdemo-session");
  std::map<std::string, int> count;
  for (const auto& r : records) ++count[r["type"].get<std::string>()];
  EXPECT_GT(count["request"], 0);
  EXPECT_EQ(count["answer"], count["request"]) << "every request answered once";
  EXPECT_GT(count["truth"], 0);
  EXPECT_EQ(count["trial"], 4);  // 2 demo trials of 2 cases
  EXPECT_EQ(count["end"], 1);
  int approved = 0;
  for (const auto& r : records) {
    if (r["type"] != "answer") continue;
    EXPECT_GE(r["taken_s"].get<double>(), 0.0);
    EXPECT_EQ(r["teacher"], "oracle");
    approved += r["verdict"] == "approve" ? 1 : 0;
  }

  // Evaluated again from the file alone: the same corrections as the session's store.
  auto args = job_args(dir, "replayed", domain + 1);
  args.insert(args.end(), {"--from-session", session});
  test::ChildProcess replayed(test::binary("deploy/experiment/cdemo_experiment"), args,
                              dir.file("replayed"));
  ASSERT_EQ(replayed.wait(300s), 0) << replayed.stderr_text();
  // The store kept every approval as an approval (docs/store.md, "Approvals"), and the
  // session rebuilds them with the corrections, ids and order included.
  const auto original = corrections_of(dir, "taught");
  const auto approvals_kept = static_cast<int>(std::count_if(
      original.begin(), original.end(), [](const auto& c) { return c.contains("kind"); }));
  EXPECT_EQ(approvals_kept, approved);
  const auto taught_corrections = original.size() - static_cast<std::size_t>(approvals_kept);
  ASSERT_GT(taught_corrections, 0U) << "the oracle revised nothing: nothing to compare";
  EXPECT_EQ(original.dump(1), corrections_of(dir, "replayed").dump(1));
  std::ifstream summary_file(dir.file("replayed_results") + "/experiment.json");
  const auto summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["rerun"]["options"]["from_session"], session);

  // Re-decided under a looser tau: a line per changed answer and a summary that counts
  // every answer.
  const std::string looser = dir.file("tau05.yaml");
  std::ofstream(looser) << "tau: 0.5\n";
  test::ChildProcess replay(test::binary("robot_agent/replay/cdemo_replay"),
                            {"--session", session, "--config", looser}, dir.file("replay"));
  ASSERT_EQ(replay.wait(60s), 0) << replay.stderr_text();
  std::istringstream out(replay.stdout_text());
  nlohmann::json last;
  int changed_lines = 0;
  for (std::string line; std::getline(out, line);) {
    last = nlohmann::json::parse(line);
    if (!last.contains("summary")) {
      ++changed_lines;
      EXPECT_TRUE(last["changed"].get<bool>());
    }
  }
  ASSERT_TRUE(last.contains("summary")) << replay.stdout_text();
  EXPECT_EQ(last["summary"]["answers"].get<int>(), count["answer"]);
  EXPECT_EQ(last["summary"]["changed"].get<int>(), changed_lines);
  EXPECT_EQ(last["summary"]["corrections_taught"].get<std::size_t>(), taught_corrections);
}

TEST(Session, ABadSessionFileIsRefusedByLine) {
  test::TempDir dir;
  const std::string bad = dir.file("bad.jsonl");
  std::ofstream(bad) << R"({"type":"header","format":"cdemo-session","version":1})"
                     << "\n"
                     << R"({"type":"answer","robot":1})"
                     << "\n";
  test::ChildProcess replay(test::binary("robot_agent/replay/cdemo_replay"), {"--session", bad},
                            dir.file("replay"));
  EXPECT_EQ(replay.wait(30s), 2);
  EXPECT_NE(replay.stderr_text().find("bad.jsonl:2: request_id: missing"), std::string::npos)
      << replay.stderr_text();
}

}  // namespace
}  // namespace cdemo
