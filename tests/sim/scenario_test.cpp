#include "cdemo/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "support/test_support.hpp"

namespace cdemo::sim {
namespace {

const std::string kGood = R"(name: t
attacker: {x: -0.6, y: 0.0, heading: 0.0}
ball: {x: 0.0, y: 0.0}
defenders:
  - {x: 0.5, y: 0.3}
  - {x: 0.5, y: -0.3}
  - {x: 1.2, y: 1.1}
time_limit: 600
seed: 1
)";

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The message with its position (":line:column" after the origin) left out; the
// positions are checked on their own below.
std::string without_position(const std::string& message) {
  return std::regex_replace(message, std::regex("^([^:]+):[0-9]+:[0-9]+:"), "$1:");
}

std::string error_of(const std::string& text, const std::string& origin = "scenarios/bad.yaml") {
  const Result<Scenario> r = parse_scenario(text, origin);
  EXPECT_FALSE(r.ok());
  return r.ok() ? std::string() : without_position(r.error().message);
}

std::string positioned_error_of(const std::string& text) {
  const Result<Scenario> r = parse_scenario(text, "scenarios/bad.yaml");
  return r.ok() ? std::string() : r.error().message;
}

TEST(Scenario, ParsesTheDocumentedForm) {
  const Result<Scenario> r = parse_scenario(kGood, "inline");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Scenario& s = r.value();
  EXPECT_EQ(s.name, "t");
  EXPECT_DOUBLE_EQ(s.attacker.x, -0.6);
  EXPECT_DOUBLE_EQ(s.attacker.heading, 0.0);
  ASSERT_EQ(s.defenders.size(), 3U);
  EXPECT_DOUBLE_EQ(s.defenders[2].x(), 1.2);
  EXPECT_DOUBLE_EQ(s.defenders[2].y(), 1.1);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 600.0);
  EXPECT_EQ(s.seed, 1U);
  EXPECT_EQ(s.origin, "inline");
}

TEST(Scenario, LoadsFromAFileAndNamesItInErrors) {
  test::TempDir dir;
  const std::string good = dir.file("good.yaml");
  std::ofstream(good) << kGood;
  const Result<Scenario> ok = load_scenario(good);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok.value().origin, good);

  const std::string bad = dir.file("bad.yaml");
  std::ofstream(bad) << replace(kGood, "  - {x: 0.5, y: -0.3}", "  - {x: abc, y: -0.3}");
  const Result<Scenario> r = load_scenario(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, bad + ":6:9: defenders[1].x: must be a number, got 'abc'");

  const Result<Scenario> missing = load_scenario(dir.file("nope.yaml"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("nope.yaml"), std::string::npos);
}

TEST(Scenario, MissingKeyIsNamed) {
  EXPECT_EQ(error_of(replace(kGood, "seed: 1\n", "")), "scenarios/bad.yaml: seed: missing");
  EXPECT_EQ(error_of(replace(kGood, "ball: {x: 0.0, y: 0.0}\n", "")),
            "scenarios/bad.yaml: ball: missing");
  EXPECT_EQ(error_of(replace(kGood, "heading: 0.0", "")),
            "scenarios/bad.yaml: attacker.heading: missing");
  EXPECT_EQ(error_of(replace(kGood, "  - {x: 1.2, y: 1.1}", "  - {x: 1.2}")),
            "scenarios/bad.yaml: defenders[2].y: missing");
}

TEST(Scenario, UnknownKeyIsNamed) {
  const std::string top = error_of(replace(kGood, "seed: 1\n", "seed: 1\nspeed: 3\n"));
  EXPECT_EQ(top.rfind("scenarios/bad.yaml: speed: unknown key", 0), 0U) << top;
  const std::string nested = error_of(replace(kGood, "{x: 0.5, y: 0.3}", "{x: 0.5, y: 0.3, z: 1}"));
  EXPECT_EQ(nested.rfind("scenarios/bad.yaml: defenders[0].z: unknown key", 0), 0U) << nested;
}

TEST(Scenario, NonNumberIsNamed) {
  EXPECT_EQ(error_of(replace(kGood, "time_limit: 600", "time_limit: soon")),
            "scenarios/bad.yaml: time_limit: must be a number, got 'soon'");
  EXPECT_EQ(error_of(replace(kGood, "heading: 0.0", "heading: [1, 2]")),
            "scenarios/bad.yaml: attacker.heading: must be a number, got a list");
  EXPECT_EQ(error_of(replace(kGood, "ball: {x: 0.0, y: 0.0}", "ball: {x: .nan, y: 0.0}")),
            "scenarios/bad.yaml: ball.x: must be a number, got '.nan'");
}

TEST(Scenario, OffFieldIsNamed) {
  const std::string d = error_of(replace(kGood, "{x: 1.2, y: 1.1}", "{x: 1.2, y: 2.3}"));
  EXPECT_EQ(d.rfind("scenarios/bad.yaml: defenders[2]: (1.2, 2.3) is off the field", 0), 0U) << d;
  const std::string a = error_of(replace(kGood, "x: -0.6", "x: -3.5"));
  EXPECT_EQ(a.rfind("scenarios/bad.yaml: attacker: ", 0), 0U) << a;
  EXPECT_NE(a.find("off the field"), std::string::npos);
  const std::string b = error_of(replace(kGood, "ball: {x: 0.0,", "ball: {x: 3.1,"));
  EXPECT_EQ(b.rfind("scenarios/bad.yaml: ball: ", 0), 0U) << b;
}

TEST(Scenario, OverlapIsNamed) {
  const std::string two = error_of(replace(kGood, "{x: 0.5, y: -0.3}", "{x: 0.55, y: 0.1}"));
  EXPECT_EQ(two.rfind("scenarios/bad.yaml: defenders[1]: overlaps defenders[0]", 0), 0U) << two;
  const std::string ball = error_of(replace(kGood, "{x: 0.5, y: 0.3}", "{x: 0.1, y: 0.1}"));
  EXPECT_EQ(ball.rfind("scenarios/bad.yaml: defenders[0]: overlaps the ball", 0), 0U) << ball;
  const std::string attacker = error_of(replace(kGood, "{x: 0.5, y: 0.3}", "{x: -0.6, y: 0.25}"));
  EXPECT_EQ(attacker.rfind("scenarios/bad.yaml: defenders[0]: overlaps the attacker", 0), 0U)
      << attacker;
  const std::string robot_ball = error_of(replace(kGood, "x: -0.6", "x: -0.1"));
  EXPECT_EQ(robot_ball.rfind("scenarios/bad.yaml: ball: overlaps the attacker", 0), 0U)
      << robot_ball;
}

TEST(Scenario, TimeLimitSeedAndDefenderCount) {
  EXPECT_EQ(error_of(replace(kGood, "time_limit: 600", "time_limit: 0"))
                .rfind("scenarios/bad.yaml: time_limit: must be positive", 0),
            0U);
  EXPECT_EQ(error_of(replace(kGood, "seed: 1", "seed: -4")),
            "scenarios/bad.yaml: seed: must be a non-negative integer, got '-4'");
  EXPECT_EQ(error_of(replace(kGood, "seed: 1", "seed: 1.5")),
            "scenarios/bad.yaml: seed: must be a non-negative integer, got '1.5'");
  EXPECT_EQ(error_of(replace(kGood, "time_limit: 600", "time_limit: -5"))
                .rfind("scenarios/bad.yaml: time_limit: must be positive", 0),
            0U);
  std::string nine = "defenders:\n";
  for (int i = 0; i < 9; ++i) nine += "  - {x: -2.5, y: " + std::to_string(-1.8 + 0.4 * i) + "}\n";
  const std::string many = error_of(replace(kGood,
                                            "defenders:\n  - {x: 0.5, y: 0.3}\n  - {x: 0.5, y: "
                                            "-0.3}\n  - {x: 1.2, y: 1.1}\n",
                                            nine));
  EXPECT_EQ(many.rfind("scenarios/bad.yaml: defenders: at most 8", 0), 0U) << many;
  // No defenders at all is a valid (empty) field.
  const Result<Scenario> none = parse_scenario(
      replace(kGood,
              "defenders:\n  - {x: 0.5, y: 0.3}\n  - {x: 0.5, y: -0.3}\n  - {x: 1.2, y: 1.1}\n",
              "defenders: []\n"),
      "inline");
  ASSERT_TRUE(none.ok()) << none.error().message;
  EXPECT_TRUE(none.value().defenders.empty());
}

TEST(Scenario, SyntaxErrorGivesLine) {
  const std::string e = positioned_error_of("name: [unclosed\n");
  EXPECT_EQ(std::regex_search(e, std::regex("^scenarios/bad.yaml:[0-9]+:[0-9]+: not valid YAML")),
            true)
      << e;
}

TEST(Scenario, TrialSeedsAreStableAndDistinct) {
  EXPECT_EQ(trial_seed(7, 3), trial_seed(7, 3));
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 20; ++s) {
    for (std::uint32_t t = 0; t < 20; ++t) seen.insert(trial_seed(s, t));
  }
  EXPECT_EQ(seen.size(), 400U);
}

TEST(Scenario, InitialWorldPlacesEverything) {
  const Scenario s = parse_scenario(kGood, "inline").value();
  const WorldState w = initial_world(s);
  EXPECT_DOUBLE_EQ(w.attacker.x, -0.6);
  EXPECT_EQ(w.defenders.size(), 3U);
  EXPECT_EQ(w.ball_replacement, s.ball);
  EXPECT_DOUBLE_EQ(w.time_s, 0.0);
}

TEST(ScenarioHostileInput, ErrorsNameLineAndColumnAndAbsurdValuesAreRefused) {
  const std::string bad_time = replace(kGood, "time_limit: 600", "time_limit: 1e-320");
  EXPECT_NE(positioned_error_of(bad_time).find(
                "time_limit: must be a finite number of ordinary size, got '1e-320'"),
            std::string::npos)
      << positioned_error_of(bad_time);
  EXPECT_EQ(std::regex_search(positioned_error_of(bad_time),
                              std::regex("^scenarios/bad.yaml:[0-9]+:13: time_limit")),
            true)
      << positioned_error_of(bad_time);
  EXPECT_NE(positioned_error_of(replace(kGood, "time_limit: 600", "time_limit: 0.5"))
                .find("time_limit: must be in [1, 86400] seconds, got 0.5"),
            std::string::npos);
  const std::string twice = kGood + "seed: 2\n";
  EXPECT_NE(positioned_error_of(twice).find("duplicate key 'seed'"), std::string::npos)
      << positioned_error_of(twice);
}

}  // namespace
}  // namespace cdemo::sim
