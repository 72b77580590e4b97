#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "cdemo/core/result.hpp"

namespace cdemo::core {

enum class DecisionPoint : std::uint8_t { kAction, kDribbleDirection };
enum class Action : std::uint8_t { kShoot, kDribble };

// The answer at a decision point: `action` for kAction, `slot` for kDribbleDirection.
struct Choice {
  Action action = Action::kShoot;
  int slot = -1;

  friend bool operator==(const Choice&, const Choice&) = default;
};

// The paper's observed state Z (Section IV-B) with the goal's bearing and range.
// Slot i covers bearings [-pi/2 + i*w, -pi/2 + (i+1)*w) with w = pi/N: slot 0 is the
// rightmost, slot N-1 the leftmost. Bearings are counter-clockwise, 0 straight ahead.
struct ObservedState {
  std::vector<float> slot_dist;          // metres to the nearest obstacle, capped
  std::vector<std::uint8_t> goal_flags;  // 1 where the slot intersects the goal
  float goal_angle = 0.0F;               // radians, bearing of the goal centre
  float goal_dist = 0.0F;                // metres to the goal centre
  std::uint32_t robot_id = 0;
  std::int64_t time_ns = 0;
};

// What a stored record is (docs/store.md, "Approvals"): a correction (the teacher
// revised the proposal; the paper's reuse rule replays it) or, beyond the paper, an
// approval (the teacher said the proposed choice is right here; only the approval veto
// reads it). Approvals share the store's ids and revisions but never count as
// corrections.
enum class CorrectionKind : std::uint8_t { kCorrection, kApproval };

// A stored state -> action patch.
struct Correction {
  std::uint64_t id = 0;
  DecisionPoint point = DecisionPoint::kAction;
  ObservedState state;
  Choice choice;
  std::uint32_t author_robot = 0;
  std::string teacher;
  std::int64_t created_ns = 0;
  std::uint64_t revision = 0;  // store revision of this version
  std::uint32_t version = 1;
  bool live = true;
  CorrectionKind kind = CorrectionKind::kCorrection;
};

[[nodiscard]] std::string_view to_string(DecisionPoint point);
[[nodiscard]] std::string_view to_string(Action action);
// "correction" or "approval".
[[nodiscard]] std::string_view to_string(CorrectionKind kind);
[[nodiscard]] Result<CorrectionKind> parse_correction_kind(std::string_view text);
[[nodiscard]] Result<DecisionPoint> parse_decision_point(std::string_view text);
[[nodiscard]] Result<Action> parse_action(std::string_view text);
// "shoot", "dribble" or "slot 7", for logs and UIs.
[[nodiscard]] std::string describe(DecisionPoint point, const Choice& choice);

}  // namespace cdemo::core
