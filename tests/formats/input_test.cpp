// Bounded input (formats/input.hpp, yaml_input.hpp) and the 64-bit range checks of the
// corrections and states readers (issue 13, "hostile input").
#include "cdemo/formats/input.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/formats/yaml_input.hpp"
#include "support/test_support.hpp"

namespace cdemo::formats {
namespace {

std::string contains_error(const std::string& message, const std::string& part) {
  return message.find(part) == std::string::npos ? "'" + part + "' not in: " + message : "";
}

// A corrections file of `count` valid entries, the one at `bad` (if any) with time_ns 2^63.
std::string corrections_text(int count, int bad = -1) {
  std::string text = "{\"format\": \"cdemo-corrections\", \"version\": 1, \"corrections\": [\n";
  for (int i = 0; i < count; ++i) {
    const std::string time = i == bad ? "9223372036854775808" : "1000";
    text += std::string(i > 0 ? ",\n" : "") + "{\"id\": " + std::to_string(i + 1) +
            ", \"point\": \"action\", \"action\": \"shoot\", \"state\": {\"time_ns\": " + time +
            ", \"slot_dist\": [1,1,1,1,1,1,1,1,1,1,1,1,1,1,1], \"goal_flags\": "
            "[0,0,0,0,0,0,0,1,0,0,0,0,0,0,0], \"goal_angle\": 0.1, \"goal_dist\": 3.0}}";
  }
  return text + "\n]}\n";
}

TEST(BoundedJson, DeepNestingIsRefusedWithLineAndColumnWithoutRecursing) {
  const std::string deep = "\n  " + std::string(100000, '[') + std::string(100000, ']');
  auto parsed = parse_json_text(deep, "deep.json");
  ASSERT_FALSE(parsed.ok());
  // The 33rd bracket, on line 2 after two spaces.
  EXPECT_EQ(parsed.error().message, "deep.json:2:35: nested deeper than 32 levels");
  auto file = parse_corrections(deep, core::DecisionConfig{}, BadEntries::kSkip, "deep.json");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(contains_error(file.error().message, "deep.json:2:35: nested deeper"), "");
  // Brackets inside strings do not count.
  EXPECT_TRUE(parse_json_text("[\"" + std::string(1000, '[') + "\"]", "s.json").ok());
}

TEST(BoundedJson, SyntaxErrorsNameLineAndColumn) {
  auto parsed = parse_json_text("{\n  \"a\": 1,\n  \"b\": tru\n}", "x.json");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.error().message.rfind("x.json:3:", 0), 0U) << parsed.error().message;
  EXPECT_EQ(contains_error(parsed.error().message, "not valid JSON"), "");
}

TEST(BoundedJson, SizeLimitAndDirectoriesAreRefusedByName) {
  test::TempDir dir;
  auto as_dir = read_input_file(dir.path().string());
  ASSERT_FALSE(as_dir.ok());
  EXPECT_EQ(as_dir.error().message, dir.path().string() + ": is a directory");
  {
    std::ofstream big(dir.file("big.json"));
    big << std::string(2000, ' ') << "{}";
  }
  auto big = read_input_file(dir.file("big.json"), InputLimits{1000, 32});
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(contains_error(big.error().message, "more than the limit of 1000"), "");
  auto corrections = read_corrections_file(dir.path().string(), core::DecisionConfig{});
  ASSERT_FALSE(corrections.ok());
  EXPECT_EQ(contains_error(corrections.error().message, "is a directory"), "");
}

TEST(BoundedJson, ShortDumpNeverPrintsAWholeContainer) {
  EXPECT_EQ(short_dump(nlohmann::json::array({1, 2, 3})), "an array of 3");
  EXPECT_EQ(short_dump(std::string(1000, 'x')).size(), 64U + 3U);
}

TEST(RangeChecks, TimeNsOf2To63IsRefusedFromAFileNamingEntryLineAndField) {
  auto file = parse_corrections(corrections_text(3, 1), core::DecisionConfig{}, BadEntries::kRefuse,
                                "c.json");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(contains_error(file.error().message, "c.json:3:"), "");
  EXPECT_EQ(contains_error(file.error().message,
                           "corrections[1]: correction 2: state.time_ns: must be an integer in "
                           "[0, 9223372036854775807], got 9223372036854775808"),
            "");
}

TEST(RangeChecks, SkippingKeepsTheGoodEntriesAndSaysWhichWasLeftOut) {
  auto file = parse_corrections(corrections_text(38, 5), core::DecisionConfig{}, BadEntries::kSkip,
                                "cache.json");
  ASSERT_TRUE(file.ok()) << file.error().message;
  EXPECT_EQ(file.value().corrections.size(), 37U);
  ASSERT_EQ(file.value().skipped.size(), 1U);
  EXPECT_EQ(contains_error(file.value().skipped[0], "cache.json:7:1: corrections[5]: correction 6"),
            "");
}

TEST(BoundedYaml, DuplicateKeysAreRefusedWithTheKeyAndBothLines) {
  auto config = parse_decision_config("tau: 0.9\nk: 5\ntau: 0.5\n", "decision.yaml");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.error().message, "decision.yaml:3:1: duplicate key 'tau' (first at line 1)");
  auto nested = parse_yaml_text("a:\n  b: 1\n  b: 2\n", "n.yaml");
  ASSERT_FALSE(nested.ok());
  EXPECT_EQ(nested.error().message, "n.yaml:3:3: duplicate key 'b' (first at line 2)");
}

TEST(BoundedYaml, DeepNestingIsRefusedBeforeYamlCppRecurses) {
  std::string compact;  // a block sequence nested 50,000 deep on one line: "- - - ... x"
  for (int i = 0; i < 50000; ++i) compact += "- ";
  for (const std::string& deep :
       {std::string(100000, '[') + std::string(100000, ']'), compact + "x\n"}) {
    auto parsed = parse_yaml_text(deep, "deep.yaml");
    ASSERT_FALSE(parsed.ok());
    EXPECT_EQ(contains_error(parsed.error().message, "nested deeper than 32 levels"), "");
    EXPECT_EQ(parsed.error().message.rfind("deep.yaml:1:", 0), 0U) << parsed.error().message;
  }
}

// Found by store_fuzz_yaml: yaml-cpp accepts an alias inside its own anchor, and the
// walk for duplicate keys went round it (fuzz_corpus/yaml/regress_self_alias_timeout.yaml).
TEST(BoundedYaml, AnAliasInsideItselfEndsTheWalk) {
  auto parsed = parse_yaml_text("b: &b [*b, *b]\n", "self.yaml");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(contains_error(parsed.error().message, "more than 10000 nodes"), "");
}

TEST(BoundedYaml, DenormalAndOutOfRangeNumbersAreRefusedWithTheRange) {
  auto k = parse_decision_config("k: 1e-320\n", "decision.yaml");
  ASSERT_FALSE(k.ok());
  EXPECT_EQ(k.error().message,
            "decision.yaml:1:4: k: must be a finite number of ordinary size, got '1e-320'");
  auto tau = parse_decision_config("gamma: 0.5\ntau: 1.5\n", "decision.yaml");
  ASSERT_FALSE(tau.ok());
  EXPECT_EQ(contains_error(tau.error().message, "decision.yaml:2:1: tau: must be in [0, 1]"), "");
}

}  // namespace
}  // namespace cdemo::formats
