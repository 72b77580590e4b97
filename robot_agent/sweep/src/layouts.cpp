#include "cdemo/sweep/layouts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

namespace cdemo::sweep {
namespace {

// Millimetres and tenths of a milliradian: a layout's file then reads back bit for bit.
double mm(double metres) { return std::round(metres * 1000.0) / 1000.0; }
double rad4(double radians) { return std::round(radians * 10000.0) / 10000.0; }

std::string number(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

std::uint64_t splitmix(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (index + 1);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

// The base scenario with only the attacker (and the name) changed, if it is a valid layout.
void add_if_valid(std::vector<sim::Scenario>& out, sim::Scenario candidate) {
  candidate.attacker = {mm(candidate.attacker.x), mm(candidate.attacker.y),
                        rad4(geometry::normalize_angle(candidate.attacker.heading))};
  candidate.ball = {mm(candidate.ball.x()), mm(candidate.ball.y())};
  if (auto ok = checked(candidate)) out.push_back(std::move(ok).value());
}

}  // namespace

Result<sim::Scenario> checked(const sim::Scenario& scenario) {
  return sim::parse_scenario(scenario_to_yaml(scenario), scenario.name);
}

std::string scenario_to_yaml(const sim::Scenario& s) {
  std::string out = "name: " + s.name + "\n";
  if (!s.description.empty()) out += "description: >-\n  " + s.description + "\n";
  out += "attacker: {x: " + number(s.attacker.x) + ", y: " + number(s.attacker.y) +
         ", heading: " + number(s.attacker.heading) + "}\n";
  out += "ball: {x: " + number(s.ball.x()) + ", y: " + number(s.ball.y()) + "}\n";
  out += "defenders:\n";
  if (s.defenders.empty()) out = out.substr(0, out.size() - 1) + " []\n";
  for (const auto& d : s.defenders) {
    out += "  - {x: " + number(d.x()) + ", y: " + number(d.y()) + "}\n";
  }
  out += "time_limit: " + number(s.time_limit_s) + "\n";
  out += "seed: " + std::to_string(s.seed) + "\n";
  return out;
}

std::vector<sim::Scenario> start_sweep(const sim::Scenario& base, const StartSweep& sweep) {
  std::vector<sim::Scenario> out;
  geometry::Vec2 line = base.ball - base.attacker.position();
  const double direction = line.norm() > 1e-9 ? std::atan2(line.y(), line.x()) : 0.0;
  const int steps = static_cast<int>(std::floor((sweep.to_m - sweep.from_m) / sweep.step_m + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double d = sweep.from_m + i * sweep.step_m;
    for (double bearing : sweep.bearings) {
      sim::Scenario s = base;
      const geometry::Vec2 start = base.ball - d * geometry::unit_vector(direction);
      s.attacker = {start.x(), start.y(), direction - bearing};
      char name[96];
      std::snprintf(name, sizeof name, "%s_d%03d_b%+04d", base.name.c_str(),
                    static_cast<int>(std::lround(d * 100)),
                    static_cast<int>(std::lround(bearing * 180.0 / std::numbers::pi)));
      s.name = name;
      s.description = "robustness sweep: start " + number(mm(d)) + " m from the ball, ball at " +
                      number(std::lround(bearing * 180.0 / std::numbers::pi)) + " deg";
      add_if_valid(out, std::move(s));
    }
  }
  return out;
}

std::vector<sim::Scenario> near_features(const sim::Scenario& base) {
  const geometry::FieldGeometry field;
  struct Spot {
    geometry::Vec2 ball;
    std::string what;
  };
  std::vector<Spot> spots = {
      {{base.ball.x(), field.half_width() - 0.06}, "left side line"},
      {{base.ball.x(), -field.half_width() + 0.06}, "right side line"},
      {{field.half_length() - 0.08, field.goal_width / 2.0 + 0.4}, "goal line, left of the goal"},
      {{field.half_length() - 0.08, -field.goal_width / 2.0 - 0.4}, "goal line, right of the goal"},
      {field.opponent_left_post() + geometry::Vec2(-0.12, 0.0), "in front of the left post"},
      {field.opponent_right_post() + geometry::Vec2(-0.12, 0.0), "in front of the right post"},
  };
  for (std::size_t i = 0; i < base.defenders.size(); ++i) {
    for (int side = 0; side < 4; ++side) {
      const double angle = side * std::numbers::pi / 2.0;
      spots.push_back(
          {base.defenders[i] + 0.2 * geometry::unit_vector(angle),
           "next to defender " + std::to_string(i) + " (side " + std::to_string(side) + ")"});
    }
  }
  std::vector<sim::Scenario> out;
  for (std::size_t i = 0; i < spots.size(); ++i) {
    sim::Scenario s = base;
    s.ball = spots[i].ball;
    // 1 m behind the ball towards the own goal, facing it; nearer when the field ends.
    const geometry::Vec2 start(std::max(-field.half_length() + 0.2, s.ball.x() - 1.0), s.ball.y());
    s.attacker = {start.x(), start.y(), 0.0};
    s.name = base.name + "_near" + std::to_string(i);
    s.description = "robustness sweep: the ball " + spots[i].what;
    add_if_valid(out, std::move(s));
  }
  return out;
}

sim::Scenario random_layout(std::uint64_t layout_seed, const RandomLayouts& config) {
  const geometry::FieldGeometry field;
  const geometry::RobotBody body;
  std::mt19937_64 rng(layout_seed);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  // Rejection sampling: each try is a whole layout, so that the draws of one layout do
  // not depend on how often an earlier part had to be redrawn.
  for (int attempt = 0; attempt < 10000; ++attempt) {
    sim::Scenario s;
    s.name = "random_" + std::to_string(layout_seed);
    s.description = "robustness sweep: random layout, seed " + std::to_string(layout_seed);
    s.seed = layout_seed;
    bool spaced = true;
    for (int i = 0; i < config.defenders && spaced; ++i) {
      const geometry::Vec2 d(mm(uniform(0.3, field.half_length() - 0.4)),
                             mm(uniform(-field.half_width() + 0.3, field.half_width() - 0.3)));
      for (const auto& other : s.defenders)
        spaced = spaced && (d - other).norm() >= config.min_spacing_m;
      s.defenders.push_back(d);
    }
    if (!spaced) continue;
    s.ball = {mm(uniform(-field.half_length() + 0.2, field.half_length() - 0.2)),
              mm(uniform(-field.half_width() + 0.2, field.half_width() - 0.2))};
    const double distance = uniform(config.min_distance_m, config.max_distance_m);
    const double from = uniform(-std::numbers::pi, std::numbers::pi);
    const geometry::Vec2 start = s.ball + distance * geometry::unit_vector(from);
    s.attacker = {mm(start.x()), mm(start.y()), rad4(uniform(-std::numbers::pi, std::numbers::pi))};
    if (std::abs(start.x()) > field.half_length() - 0.1 ||
        std::abs(start.y()) > field.half_width() - 0.1) {
      continue;
    }
    // Clear of each other by a little more than touching, as a referee would place them.
    bool clear = (s.attacker.position() - s.ball).norm() >= body.radius + 0.1;
    for (const auto& d : s.defenders) {
      clear = clear && (d - s.attacker.position()).norm() >= 2.0 * body.radius + 0.05 &&
              (d - s.ball).norm() >= body.radius + 0.1;
    }
    if (!clear) continue;
    if (auto ok = checked(s)) return std::move(ok).value();
  }
  throw std::runtime_error("random_layout: no valid layout for seed " +
                           std::to_string(layout_seed) + " in 10000 tries");
}

std::vector<sim::Scenario> random_layouts(const RandomLayouts& config) {
  std::vector<sim::Scenario> out;
  out.reserve(static_cast<std::size_t>(std::max(0, config.count)));
  for (int i = 0; i < config.count; ++i) {
    out.push_back(random_layout(splitmix(config.seed, static_cast<std::uint64_t>(i)), config));
  }
  return out;
}

}  // namespace cdemo::sweep
