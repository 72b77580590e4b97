#pragma once

#include <cstddef>
#include <iosfwd>

#include "cdemo/core/reuse.hpp"
#include "cdemo/session/session.hpp"

namespace cdemo::replay {

struct SessionReplayStats {
  std::size_t answers = 0;
  std::size_t changed = 0;               // answers whose verdict would change
  std::size_t approvals_to_revise = 0;   // approved, but the replayed robot would differ
  std::size_t revisions_to_approve = 0;  // revised, but the replayed robot would do it anyway
};

// Re-decides every answered request of a recorded session under `decider`'s config:
// the robot's proposal there (hand-coded in demo mode, the corrected choice in ask
// mode) with the corrections the session had taught before that answer, and the
// answer the teacher would then have had to give for the robot to do what it did
// (approve when the proposal already is the recorded choice, else revise to it). One
// JSON line per answer whose verdict would change (every answer with `all`), then a
// summary line (docs/formats.md, "cdemo_replay --session").
SessionReplayStats replay_session(const session::Session& recorded,
                                  const core::CorrectiveDecider& decider, std::ostream& out,
                                  bool all);

}  // namespace cdemo::replay
