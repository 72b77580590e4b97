#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cdemo/core/result.hpp"
#include "cdemo/sim/field.hpp"
#include "cdemo/sim/world_state.hpp"

namespace cdemo::sim {

// One placement of the dribbling challenge, as read from scenarios/*.yaml.
struct Scenario {
  std::string name;
  std::string description;  // optional in the file
  Pose2 attacker;
  Vec2 ball = Vec2::Zero();
  std::vector<Vec2> defenders;
  double time_limit_s = 600.0;
  std::uint64_t seed = 0;
  std::string origin;  // file path (or label) the scenario came from, for messages
};

inline constexpr std::size_t kMaxDefenders = 8;  // WorldTruth bounds the sequence at 8

// Parses YAML text; `origin` prefixes every error ("<origin>: <key>: <reason>").
// Checks: known keys only, numbers where numbers belong, robots and ball inside the
// field lines, no two bodies overlapping, time_limit > 0, seed a non-negative integer,
// 0..8 defenders.
[[nodiscard]] Result<Scenario> parse_scenario(const std::string& text, const std::string& origin,
                                              const FieldGeometry& field = {},
                                              const RobotBody& body = {});
[[nodiscard]] Result<Scenario> load_scenario(const std::string& path,
                                             const FieldGeometry& field = {},
                                             const RobotBody& body = {});

// The ground truth at the start of a trial of `scenario`.
[[nodiscard]] WorldState initial_world(const Scenario& scenario, const FieldGeometry& field = {},
                                       const RobotBody& body = {});

// Seed of trial `trial` of a run of a scenario seeded `scenario_seed` (splitmix64 of
// both), so that every trial is reproducible on its own.
[[nodiscard]] std::uint64_t trial_seed(std::uint64_t scenario_seed, std::uint32_t trial);

}  // namespace cdemo::sim
