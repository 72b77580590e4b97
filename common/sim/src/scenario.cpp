#include "cdemo/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>

#include "cdemo/formats/yaml_input.hpp"

namespace cdemo::sim {
namespace {

// Longest scenario worth simulating, and the shortest: a trial needs a few steps.
constexpr double kMinTimeLimitS = 1.0;
constexpr double kMaxTimeLimitS = 86400.0;

// Thrown inside the parser only; turned into an Error at the boundary. `at` is the
// node the failure is about, for its line and column.
struct ParseFailure {
  std::string key;
  std::string reason;
  YAML::Node at;
};

[[noreturn]] void fail(std::string key, std::string reason, const YAML::Node& at = YAML::Node()) {
  throw ParseFailure{std::move(key), std::move(reason), at};
}

std::string describe_node(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "nothing";
}

void reject_unknown_keys(const YAML::Node& map, const std::string& where,
                         std::initializer_list<std::string_view> known) {
  for (const auto& item : map) {
    const std::string key = item.first.as<std::string>();
    bool found = false;
    for (std::string_view k : known) found = found || k == key;
    if (!found) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(where.empty() ? key : where + "." + key, "unknown key (expected one of: " + list + ")",
           item.first);
    }
  }
}

const YAML::Node require_key(const YAML::Node& map, const std::string& where,
                             const std::string& key) {
  const YAML::Node node = map[key];
  if (!node.IsDefined() || node.IsNull()) {
    fail(where.empty() ? key : where + "." + key, "missing", node.IsDefined() ? node : map);
  }
  return node;
}

double to_number(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(key, "must be a number, got " + describe_node(node), node);
  auto value = formats::yaml_number(node);
  if (!value) fail(key, value.error().message, node);
  return value.value();
}

double number_at(const YAML::Node& map, const std::string& where, const std::string& key) {
  return to_number(require_key(map, where, key), where.empty() ? key : where + "." + key);
}

void require_map(const YAML::Node& node, const std::string& key) {
  if (!node.IsMap())
    fail(key, "must be a mapping like {x: 0.0, y: 0.0}, got " + describe_node(node), node);
}

Vec2 read_point(const YAML::Node& node, const std::string& key, const FieldGeometry& field,
                std::initializer_list<std::string_view> known) {
  require_map(node, key);
  reject_unknown_keys(node, key, known);
  const Vec2 p(number_at(node, key, "x"), number_at(node, key, "y"));
  if (!inside_field_lines(field, p)) {
    std::ostringstream out;
    out << "(" << p.x() << ", " << p.y()
        << ") is off the field (|x| <= " << field.half_length() + field.line_width / 2.0
        << ", |y| <= " << field.half_width() + field.line_width / 2.0 << ")";
    fail(key, out.str(), node);
  }
  return p;
}

std::string fmt_distance(double d) {
  std::ostringstream out;
  out.precision(3);
  out << d;
  return out.str();
}

Scenario parse_root(const YAML::Node& root, const FieldGeometry& field, const RobotBody& body) {
  if (!root.IsMap()) {
    fail("(root)", "must be a mapping with name, attacker, ball, defenders, ...", root);
  }
  reject_unknown_keys(
      root, "", {"name", "description", "attacker", "ball", "defenders", "time_limit", "seed"});
  Scenario s;
  const YAML::Node name = require_key(root, "", "name");
  if (!name.IsScalar() || name.Scalar().empty()) fail("name", "must be a non-empty string", name);
  s.name = name.Scalar();
  if (const YAML::Node d = root["description"]; d.IsDefined() && !d.IsNull()) {
    if (!d.IsScalar()) fail("description", "must be a string", d);
    s.description = d.Scalar();
  }

  const YAML::Node attacker = require_key(root, "", "attacker");
  const Vec2 a = read_point(attacker, "attacker", field, {"x", "y", "heading"});
  s.attacker = Pose2{a.x(), a.y(), number_at(attacker, "attacker", "heading")};
  s.ball = read_point(require_key(root, "", "ball"), "ball", field, {"x", "y"});

  const YAML::Node defenders = require_key(root, "", "defenders");
  if (!defenders.IsSequence())
    fail("defenders", "must be a list of {x, y}, got " + describe_node(defenders), defenders);
  if (defenders.size() > kMaxDefenders) {
    fail("defenders",
         "at most " + std::to_string(kMaxDefenders) + " defenders, got " +
             std::to_string(defenders.size()),
         defenders);
  }
  for (std::size_t i = 0; i < defenders.size(); ++i) {
    s.defenders.push_back(
        read_point(defenders[i], "defenders[" + std::to_string(i) + "]", field, {"x", "y"}));
  }

  s.time_limit_s = number_at(root, "", "time_limit");
  if (s.time_limit_s <= 0.0) {
    fail("time_limit", "must be positive seconds, got " + fmt_distance(s.time_limit_s),
         root["time_limit"]);
  }
  if (s.time_limit_s < kMinTimeLimitS || s.time_limit_s > kMaxTimeLimitS) {
    std::ostringstream range;
    range << "must be in [" << kMinTimeLimitS << ", " << kMaxTimeLimitS << "] seconds, got "
          << s.time_limit_s;
    fail("time_limit", range.str(), root["time_limit"]);
  }

  const YAML::Node seed = require_key(root, "", "seed");
  if (!seed.IsScalar()) {
    fail("seed", "must be a non-negative integer, got " + describe_node(seed), seed);
  }
  {
    const std::string& text = seed.Scalar();
    std::uint64_t value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size()) {
      fail("seed", "must be a non-negative integer, got '" + text.substr(0, 64) + "'", seed);
    }
    s.seed = value;
  }

  // Bodies may not start touching: that would be a foul before the first step.
  const double robot_gap = 2.0 * body.radius;
  const double ball_gap = body.radius + kBallRadius;
  if ((s.attacker.position() - s.ball).norm() < ball_gap) {
    fail("ball", "overlaps the attacker (closer than " + fmt_distance(ball_gap) + " m)",
         root["ball"]);
  }
  for (std::size_t i = 0; i < s.defenders.size(); ++i) {
    const std::string key = "defenders[" + std::to_string(i) + "]";
    for (std::size_t j = 0; j < i; ++j) {
      const double d = (s.defenders[i] - s.defenders[j]).norm();
      if (d < robot_gap) {
        fail(key,
             "overlaps defenders[" + std::to_string(j) + "] (" + fmt_distance(d) +
                 " m apart, need " + fmt_distance(robot_gap) + ")",
             defenders[i]);
      }
    }
    const double to_attacker = (s.defenders[i] - s.attacker.position()).norm();
    if (to_attacker < robot_gap) {
      fail(key,
           "overlaps the attacker (" + fmt_distance(to_attacker) + " m apart, need " +
               fmt_distance(robot_gap) + ")",
           defenders[i]);
    }
    const double to_ball = (s.defenders[i] - s.ball).norm();
    if (to_ball < ball_gap) {
      fail(key,
           "overlaps the ball (" + fmt_distance(to_ball) + " m apart, need " +
               fmt_distance(ball_gap) + ")",
           defenders[i]);
    }
  }
  return s;
}

}  // namespace

Result<Scenario> parse_scenario(const std::string& text, const std::string& origin,
                                const FieldGeometry& field, const RobotBody& body) {
  auto root = formats::parse_yaml_text(text, origin, formats::kSmallFileLimits);
  if (!root) return root.error();
  try {
    Scenario s = parse_root(root.value(), field, body);
    s.origin = origin;
    return s;
  } catch (const ParseFailure& f) {
    return Error{formats::yaml_where(origin, f.at) + ": " + f.key + ": " + f.reason};
  } catch (const YAML::Exception& e) {
    return Error{origin + ": " + e.what()};
  }
}

Result<Scenario> load_scenario(const std::string& path, const FieldGeometry& field,
                               const RobotBody& body) {
  auto text = formats::read_input_file(path, formats::kSmallFileLimits);
  if (!text) return text.error();
  return parse_scenario(text.value(), path, field, body);
}

WorldState initial_world(const Scenario& scenario, const FieldGeometry& field,
                         const RobotBody& body) {
  WorldState world;
  world.field = field;
  world.body = body;
  world.attacker = scenario.attacker;
  world.ball = scenario.ball;
  world.ball_replacement = scenario.ball;
  for (const Vec2& p : scenario.defenders) {
    Defender d;
    d.position = p;
    // Stationary defenders face the attacker's side of the field.
    d.heading = std::atan2(scenario.attacker.y - p.y(), scenario.attacker.x - p.x());
    world.defenders.push_back(d);
  }
  world.time_s = 0.0;
  return world;
}

std::uint64_t trial_seed(std::uint64_t scenario_seed, std::uint32_t trial) {
  // splitmix64 twice, so that neighbouring seeds and trials land far apart.
  auto mix = [](std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  };
  return mix(mix(scenario_seed) ^ (static_cast<std::uint64_t>(trial) + 1ULL));
}

}  // namespace cdemo::sim
