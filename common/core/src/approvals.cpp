#include "cdemo/core/approvals.hpp"

#include <cstdio>

namespace cdemo::core {

Decision apply_approval_veto(Decision decision, const ObservedState& state,
                             const CorrectionLookup* approvals) {
  if (approvals == nullptr || decision.source != DecisionSource::kCorrection ||
      !decision.best_match) {
    return decision;
  }
  const auto approval = approvals->best_match(decision.point, state);
  if (!approval) return decision;
  const bool same = decision.point == DecisionPoint::kAction
                        ? approval->choice.action == decision.best_match->choice.action
                        : approval->choice.slot == decision.best_match->choice.slot;
  if (same) return decision;  // that approval agrees with the correction
  // Ties go to the approval: a correction fires only where it is strictly closer.
  if (approval->similarity < decision.best_match->similarity) return decision;
  char text[160];
  std::snprintf(text, sizeof text,
                "correction %llu (similarity %.3f) is no closer than approval %llu (%.3f) of %s "
                "(approval veto); hand-coded choice",
                static_cast<unsigned long long>(decision.best_match->correction_id),
                decision.best_match->similarity,
                static_cast<unsigned long long>(approval->correction_id), approval->similarity,
                describe(decision.point, approval->choice).c_str());
  decision.final_choice = decision.hand_coded;
  decision.source = DecisionSource::kHandCoded;
  decision.reason = text;
  return decision;
}

}  // namespace cdemo::core
