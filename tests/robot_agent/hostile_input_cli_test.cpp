// Hostile input to the real programs (issue 13): deep JSON, 64-bit overflow, a cache
// with one bad entry, a directory as input, and out-of-range flags. Each program runs
// as a process; the test checks its exit code and what it says.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cdemo/formats/json_formats.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

struct Outcome {
  int code = -1;
  std::string err;
};

Outcome run(const std::string& program, const std::vector<std::string>& args,
            const test::TempDir& dir, const std::string& name) {
  test::ChildProcess p(test::binary(program), args, dir.file(name));
  Outcome r;
  r.code = p.wait(60s);
  r.err = p.stderr_text() + p.stdout_text();
  return r;
}

const char* const kReplay = "robot_agent/replay/cdemo_replay";
const char* const kStore = "corrections_store/corrections_store";
const char* const kAgent = "robot_agent/app/robot_agent";
const char* const kExperiment = "deploy/experiment/cdemo_experiment";

std::string write(const test::TempDir& dir, const std::string& name, const std::string& text) {
  std::ofstream out(dir.file(name), std::ios::binary);
  out << text;
  return dir.file(name);
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// What the programs kept of a refused cache: the contents of each <name>.rejected-*.
std::vector<std::string> kept_copies(const test::TempDir& dir, const std::string& name) {
  std::vector<std::string> copies;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    if (entry.path().filename().string().rfind(name + ".rejected-", 0) == 0) {
      copies.push_back(read(entry.path().string()));
    }
  }
  return copies;
}

std::string deep_json() { return std::string(100000, '[') + std::string(100000, ']') + "\n"; }

// `count` valid corrections, the one at `bad` (if any) with time_ns 2^63.
std::string corrections_text(int count, int bad = -1) {
  std::string text = "{\"format\": \"cdemo-corrections\", \"version\": 1, \"corrections\": [\n";
  for (int i = 0; i < count; ++i) {
    const std::string time = i == bad ? "9223372036854775808" : "1000";
    text += std::string(i > 0 ? ",\n" : "") + "{\"id\": " + std::to_string(i + 1) +
            ", \"point\": \"action\", \"action\": \"shoot\", \"state\": {\"time_ns\": " + time +
            ", \"slot_dist\": [1,1,1,1,1,1,1,1,1,1,1,1,1,1," + std::to_string(1.0 + i / 100.0) +
            "], \"goal_flags\": [0,0,0,0,0,0,0,1,0,0,0,0,0,0,0], \"goal_angle\": 0.1, "
            "\"goal_dist\": 3.0}}";
  }
  return text + "\n]}\n";
}

#define EXPECT_SAYS(run, text)                                                              \
  EXPECT_NE((run).err.find(text), std::string::npos) << "expected '" << (text) << "' in:\n" \
                                                     << (run).err

TEST(HostileInputCli, DeepJsonIsRefusedWithLineAndColumnByEveryReader) {
  test::TempDir dir;
  const std::string deep = write(dir, "deep.json", deep_json());
  const std::string scenario = test::source_path("scenarios/case1.yaml");
  const Outcome replay_states = run(kReplay, {deep}, dir, "replay_states");
  EXPECT_EQ(replay_states.code, 1);
  EXPECT_SAYS(replay_states, "deep.json:1:33: nested deeper than 32 levels");
  const Outcome replay_corrections = run(kReplay, {"-c", deep, deep}, dir, "replay_corrections");
  EXPECT_EQ(replay_corrections.code, 2);
  EXPECT_SAYS(replay_corrections, "deep.json:1:33: nested deeper than 32 levels");
  const Outcome import = run(kStore, {"--db", dir.file("c.db"), "import", deep}, dir, "import");
  EXPECT_EQ(import.code, 1);
  EXPECT_SAYS(import, "deep.json:1:33: nested deeper than 32 levels");
  const Outcome agent = run(kAgent,
                            {"--scenario", scenario, "--mode", "ha+cd", "--corrections", deep,
                             "--trials", "1", "--no-plot"},
                            dir, "agent");
  EXPECT_EQ(agent.code, 2);
  EXPECT_SAYS(agent, "deep.json:1:33: nested deeper than 32 levels");
  const std::string cache = write(dir, "cache.json", deep_json());
  const Outcome cached = run(
      kAgent,
      {"--scenario", scenario, "--mode", "ha+cd", "--cache", cache, "--trials", "1", "--no-plot",
       "--wait-store-ms", "0", "--domain", std::to_string(test::unique_domain_id())},
      dir, "cached");
  EXPECT_EQ(cached.code, 0);
  EXPECT_SAYS(cached, "cache.json:1:33: nested deeper than 32 levels");
  // The cache is rewritten (with what the robot has), but only after the file as read
  // was kept, and the log says where.
  EXPECT_SAYS(cached, "the file as read is kept as " + cache + ".rejected-");
  EXPECT_EQ(kept_copies(dir, "cache.json"), std::vector<std::string>{deep_json()});
}

TEST(HostileInputCli, SyntaxErrorsNameLineAndColumn) {
  test::TempDir dir;
  const std::string bad = write(dir, "bad.json", "{\n  \"format\": \"cdemo-corrections\",\n  x\n}");
  const Outcome import = run(kStore, {"--db", dir.file("c.db"), "import", bad}, dir, "import");
  EXPECT_EQ(import.code, 1);
  EXPECT_SAYS(import, "bad.json:3:3: not valid JSON");
}

TEST(HostileInputCli, TimeNsOverflowIsRefusedByImportAndNothingIsStored) {
  test::TempDir dir;
  const std::string file = write(dir, "over.json", corrections_text(3, 2));
  const Outcome import = run(kStore, {"--db", dir.file("c.db"), "import", file}, dir, "import");
  EXPECT_EQ(import.code, 1);
  EXPECT_SAYS(import, "over.json:4:1: corrections[2]: correction 3: state.time_ns");
  EXPECT_FALSE(std::filesystem::exists(dir.file("c.db")) &&
               run(kStore, {"--db", dir.file("c.db"), "stats"}, dir, "stats")
                       .err.find("revision        0") == std::string::npos);
}

TEST(HostileInputCli, ACacheWithOneBadEntryKeepsTheGoodOnesAndTheFile) {
  test::TempDir dir;
  const std::string original = corrections_text(38, 7);
  const std::string cache = write(dir, "cache.json", original);
  const Outcome agent =
      run(kAgent,
          {"--scenario", test::source_path("scenarios/case1.yaml"), "--mode", "ha+cd", "--cache",
           cache, "--trials", "1", "--no-plot", "--wait-store-ms", "0", "--domain",
           std::to_string(test::unique_domain_id())},
          dir, "agent");
  EXPECT_EQ(agent.code, 0) << agent.err;
  EXPECT_SAYS(agent, "cache.json:9:1: corrections[7]: correction 8: state.time_ns");
  EXPECT_SAYS(agent, "37 corrections");
  auto rewritten = formats::read_corrections_file(cache, core::DecisionConfig{});
  ASSERT_TRUE(rewritten.ok()) << rewritten.error().message;
  EXPECT_EQ(rewritten.value().corrections.size(), 37U);
  EXPECT_EQ(kept_copies(dir, "cache.json"), std::vector<std::string>{original});
}

TEST(HostileInputCli, ADirectoryAsInputExitsNonZeroSayingSo) {
  test::TempDir dir;
  const std::string folder = dir.path().string();
  const Outcome replay = run(kReplay, {folder}, dir, "replay");
  EXPECT_EQ(replay.code, 2);
  EXPECT_SAYS(replay, folder + ": is a directory");
  const Outcome corrections = run(kReplay, {"-c", folder, "-"}, dir, "corrections");
  EXPECT_EQ(corrections.code, 2);
  EXPECT_SAYS(corrections, folder + ": is a directory");
  const Outcome scenario = run(kAgent, {"--scenario", folder}, dir, "scenario");
  EXPECT_EQ(scenario.code, 2);
  EXPECT_SAYS(scenario, folder + ": is a directory");
}

TEST(HostileInputCli, OutOfRangeFlagsAreRefusedWithTheRange) {
  test::TempDir dir;
  const std::string scenario = test::source_path("scenarios/case1.yaml");
  const Outcome robot_id =
      run(kAgent, {"--scenario", scenario, "--robot-id", "-1"}, dir, "robot_id");
  EXPECT_NE(robot_id.code, 0);
  EXPECT_SAYS(robot_id, "--robot-id: must be an integer in [1, 4294967295], got '-1'");
  const Outcome domain = run(kAgent, {"--scenario", scenario, "--domain", "233"}, dir, "domain");
  EXPECT_NE(domain.code, 0);
  EXPECT_SAYS(domain, "--domain: must be an integer in [0, 232], got '233'");
  const Outcome results = run(kAgent,
                              {"--scenario", scenario, "--trials", "1", "--no-plot", "--results",
                               dir.file("missing/folder/r.json")},
                              dir, "results");
  EXPECT_EQ(results.code, 2);
  EXPECT_SAYS(results, "--results: " + dir.file("missing/folder/r.json") + ": folder");
  const Outcome show = run(kStore, {"--db", dir.file("c.db"), "show", "--", "-1"}, dir, "show");
  EXPECT_NE(show.code, 0);
  EXPECT_SAYS(show, "must be an integer in [1, 9223372036854775807], got '-1'");
  const Outcome experiment = run(kExperiment, {"--domain", "-1"}, dir, "experiment");
  EXPECT_NE(experiment.code, 0);
  EXPECT_SAYS(experiment, "--domain: must be an integer in [0, 232], got '-1'");
}

}  // namespace
}  // namespace cdemo
