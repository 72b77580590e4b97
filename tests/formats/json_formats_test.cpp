#include "cdemo/formats/json_formats.hpp"

#include <gtest/gtest.h>

#include <regex>

#include "cdemo/core/free_space.hpp"
#include "support/test_support.hpp"

namespace cdemo::formats {
namespace {

using nlohmann::json;

core::DecisionConfig config;

json good_state() { return state_to_json(core::make_open_state(config, 0.1F, 2.5F)); }

std::string state_error(const json& j) {
  auto r = state_from_json(j, config);
  return r.ok() ? "" : r.error().message;
}

TEST(StateJson, RoundTrips) {
  auto s = core::make_open_state(config, 0.3F, 2.0F);
  s.slot_dist[2] = 1.25F;
  s.robot_id = 3;
  auto back = state_from_json(state_to_json(s), config);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back.value().slot_dist, s.slot_dist);
  EXPECT_EQ(back.value().goal_flags, s.goal_flags);
  EXPECT_EQ(back.value().robot_id, 3U);
}

TEST(StateJson, NamesTheBadField) {
  auto j = good_state();
  j["slot_dist"][4] = "far";
  EXPECT_EQ(state_error(j), "slot_dist[4]: must be a number, got \"far\"");
  j = good_state();
  j["slot_dist"].erase(0);
  EXPECT_EQ(state_error(j), "slot_dist has 14 slots, expected 15");
  j = good_state();
  j["slot_dist"][1] = -2;
  EXPECT_NE(state_error(j).find("slot_dist[1] is negative"), std::string::npos);
  j = good_state();
  j.erase("goal_angle");
  EXPECT_EQ(state_error(j), "goal_angle: missing");
  j = good_state();
  j["colour"] = "red";
  EXPECT_EQ(state_error(j), "state: unknown key 'colour'");
  j = good_state();
  j["goal_flags"][0] = 3;
  EXPECT_EQ(state_error(j), "goal_flags[0]: must be true/false or 0/1, got 3");
}

TEST(CorrectionsFile, RoundTripsThroughAFile) {
  test::TempDir dir;
  CorrectionsFile file;
  file.revision = 12;
  core::Correction a;
  a.id = 1;
  a.state = core::make_open_state(config, 0.0F, 3.0F);
  a.choice = {core::Action::kShoot, -1};
  a.teacher = "alice";
  core::Correction b = a;
  b.id = 2;
  b.point = core::DecisionPoint::kDribbleDirection;
  b.choice = {core::Action::kDribble, 11};
  b.live = false;
  file.corrections = {a, b};
  ASSERT_TRUE(write_corrections_file(dir.file("c.json"), file).ok());
  auto read = read_corrections_file(dir.file("c.json"), config);
  ASSERT_TRUE(read.ok()) << read.error().message;
  EXPECT_EQ(read.value().revision, 12U);
  ASSERT_EQ(read.value().corrections.size(), 2U);
  EXPECT_EQ(read.value().corrections[1].choice.slot, 11);
  EXPECT_FALSE(read.value().corrections[1].live);
  EXPECT_EQ(read.value().corrections[0].teacher, "alice");
}

TEST(CorrectionsFile, ErrorsNameTheEntryAndField) {
  // The file's name, line and column come first (input_test.cpp checks them).
  auto parse_error = [](const std::string& text) {
    auto r = parse_corrections(text, config, BadEntries::kRefuse, "c.json");
    const std::string message = r.ok() ? "" : r.error().message;
    return std::regex_replace(message, std::regex("^c\\.json(:[0-9]+:[0-9]+)?: "), "");
  };
  EXPECT_EQ(parse_error("not json").rfind("not valid JSON: ", 0), 0U) << parse_error("not json");
  EXPECT_EQ(parse_error(R"({"format":"other","version":1,"corrections":[]})"),
            "format: expected 'cdemo-corrections', got 'other'");
  EXPECT_EQ(parse_error(R"({"format":"cdemo-corrections","version":2,"corrections":[]})"),
            "version: this build reads version 1, file has 2");
  json entry = {{"id", 5}, {"point", "dribble_direction"}, {"state", good_state()}, {"slot", 15}};
  json file = {{"format", "cdemo-corrections"}, {"version", 1}, {"corrections", {entry}}};
  EXPECT_EQ(parse_error(file.dump()),
            "corrections[0]: correction 5: slot: must be an integer in [0, 14], got 15");
  entry["slot"] = 3;
  file["corrections"] = {entry, entry};
  EXPECT_EQ(parse_error(file.dump()), "corrections[1]: duplicate id 5");
  entry["state"]["slot_dist"][0] = 9.0;
  file["corrections"] = {entry};
  EXPECT_NE(parse_error(file.dump()).find("corrections[0]: correction 5: state.slot_dist[0]"),
            std::string::npos);
}

}  // namespace
}  // namespace cdemo::formats
