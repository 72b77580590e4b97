#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>

#include "cdemo/core/reuse.hpp"

namespace cdemo::replay {

struct ReplayStats {
  std::size_t lines = 0;    // non-empty input lines
  std::size_t decided = 0;  // lines answered
  std::size_t failed = 0;   // lines refused (reported on the error stream)
};

// Answers "why did the robot do that?" for every JSON Lines state on `in`: one JSON
// line on `out` per good input line, one "origin:N: reason" (with the column for a
// syntax error) on `err` per bad one. Each line is bounded (formats/input.hpp).
// A line may name its decision point ("point"); without one the robot's own flow
// is replayed: the action point, then the dribble direction if the action is dribble.
[[nodiscard]] ReplayStats replay_states(std::istream& in, std::ostream& out, std::ostream& err,
                                        const core::CorrectiveDecider& decider,
                                        const core::CorrectionLookup& corrections,
                                        const std::string& origin = "input");

}  // namespace cdemo::replay
