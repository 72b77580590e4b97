#include "cdemo/replay/replay.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cdemo/formats/json_formats.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

std::vector<json> lines_of(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(json::parse(line));
  return out;
}

TEST(Replay, ExplainsEachLineOfTheExampleFiles) {
  test::TempDir dir;
  test::ChildProcess tool(test::binary("robot_agent/replay/cdemo_replay"),
                          {"-c", test::source_path("docs/examples/corrections.json"),
                           test::source_path("docs/examples/states.jsonl")},
                          dir.file("replay"));
  ASSERT_EQ(tool.wait(10s), 0) << tool.stderr_text();
  const auto out = lines_of(tool.stdout_text());
  ASSERT_EQ(out.size(), 4U);
  // Line 1: the corridor state is near correction 1, which says shoot.
  const auto& first = out[0]["decisions"][0];
  EXPECT_EQ(first["hand_coded"], "dribble");
  EXPECT_EQ(first["final"], "shoot");
  EXPECT_EQ(first["source"], "correction");
  EXPECT_EQ(first["best_match"]["correction_id"], 1);
  EXPECT_GT(first["best_match"]["similarity"].get<double>(), 0.9);
  // Line 2 asks for the dribble-direction point only, and matches correction 2.
  ASSERT_EQ(out[1]["decisions"].size(), 1U);
  EXPECT_EQ(out[1]["decisions"][0]["point"], "dribble_direction");
  EXPECT_EQ(out[1]["decisions"][0]["final"], 9);
  // Line 4: goal behind, dribble, then the direction point as well.
  ASSERT_EQ(out[3]["decisions"].size(), 2U);
  EXPECT_EQ(out[3]["decisions"][1]["final"], 14);
  EXPECT_EQ(out[3]["decisions"][1]["source"], "hand-coded");
}

TEST(Replay, ReportsMalformedLinesAndGoesOn) {
  test::TempDir dir;
  test::ChildProcess tool(test::binary("robot_agent/replay/cdemo_replay"),
                          {"-c", test::source_path("docs/examples/corrections.json"),
                           test::source_path("docs/examples/states_with_errors.jsonl")},
                          dir.file("replay"));
  EXPECT_EQ(tool.wait(10s), 1);
  const auto err = tool.stderr_text();
  EXPECT_NE(err.find("states_with_errors.jsonl:2: slot_dist has 14 slots, expected 15"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("states_with_errors.jsonl:3:"), std::string::npos) << err;
  EXPECT_NE(err.find(": not valid JSON: "), std::string::npos) << err;
  EXPECT_NE(err.find("states_with_errors.jsonl:4: slot_dist[7] is negative"), std::string::npos)
      << err;
  EXPECT_EQ(lines_of(tool.stdout_text()).size(), 1U);
}

TEST(Replay, BadCorrectionsFileIsRefusedWithItsName) {
  test::TempDir dir;
  {
    std::ofstream bad(dir.file("bad.json"));
    bad << R"({"format":"cdemo-corrections","version":1,"corrections":[{"id":1}]})";
  }
  test::ChildProcess tool(
      test::binary("robot_agent/replay/cdemo_replay"),
      {"-c", dir.file("bad.json"), test::source_path("docs/examples/states.jsonl")},
      dir.file("replay"));
  EXPECT_EQ(tool.wait(10s), 2);
  EXPECT_NE(tool.stderr_text().find("bad.json:1:58: corrections[0]: correction 1: point: missing"),
            std::string::npos)
      << tool.stderr_text();
}

TEST(Replay, InProcessEmptyDatabase) {
  core::DecisionConfig config;
  core::CorrectiveDecider decider(config);
  core::CorrectionDatabase empty(config);
  std::istringstream in(formats::state_to_json(core::make_open_state(config, 0.0F, 2.0F)).dump() +
                        "\n\n");
  std::ostringstream out, err;
  const auto stats = replay::replay_states(in, out, err, decider, empty);
  EXPECT_EQ(stats.lines, 1U);
  EXPECT_EQ(stats.failed, 0U);
  const auto j = json::parse(out.str());
  EXPECT_TRUE(j["decisions"][0]["best_match"].is_null());
  EXPECT_EQ(j["decisions"][0]["final"], "shoot");
}

}  // namespace
}  // namespace cdemo
