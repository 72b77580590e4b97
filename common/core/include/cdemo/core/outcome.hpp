#pragma once

#include <cstdint>
#include <string_view>

// How a trial ended (Table I of the paper); kNone while it runs. In the core so that
// the robot, the station and the simulator name outcomes one way (issue 26: the
// station re-spelled the simulator's names because the type lived in the simulator).
namespace cdemo::core {

enum class Outcome : std::uint8_t { kNone, kGoal, kOwnGoal, kOut, kMissed, kTimeout };
// "running", "goal", "own goal", "out", "missed", "timeout".
[[nodiscard]] std::string_view to_string(Outcome outcome);
[[nodiscard]] bool is_terminal(Outcome outcome);

}  // namespace cdemo::core
