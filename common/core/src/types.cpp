#include "cdemo/core/types.hpp"

#include <string>

namespace cdemo::core {

std::string_view to_string(DecisionPoint point) {
  return point == DecisionPoint::kAction ? "action" : "dribble_direction";
}

std::string_view to_string(Action action) { return action == Action::kShoot ? "shoot" : "dribble"; }

Result<DecisionPoint> parse_decision_point(std::string_view text) {
  if (text == "action") return DecisionPoint::kAction;
  if (text == "dribble_direction") return DecisionPoint::kDribbleDirection;
  return Error{"unknown decision point '" + std::string(text) +
               "' (expected 'action' or 'dribble_direction')"};
}

Result<Action> parse_action(std::string_view text) {
  if (text == "shoot") return Action::kShoot;
  if (text == "dribble") return Action::kDribble;
  return Error{"unknown action '" + std::string(text) + "' (expected 'shoot' or 'dribble')"};
}

std::string_view to_string(CorrectionKind kind) {
  return kind == CorrectionKind::kApproval ? "approval" : "correction";
}

Result<CorrectionKind> parse_correction_kind(std::string_view text) {
  if (text == "correction") return CorrectionKind::kCorrection;
  if (text == "approval") return CorrectionKind::kApproval;
  return Error{"unknown kind '" + std::string(text) + "' (expected 'correction' or 'approval')"};
}

std::string describe(DecisionPoint point, const Choice& choice) {
  if (point == DecisionPoint::kAction) return std::string(to_string(choice.action));
  return "slot " + std::to_string(choice.slot);
}

}  // namespace cdemo::core
