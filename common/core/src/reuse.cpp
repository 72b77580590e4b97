#include "cdemo/core/reuse.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace cdemo::core {

std::string_view to_string(DecisionSource source) {
  switch (source) {
    case DecisionSource::kHandCoded:
      return "hand-coded";
    case DecisionSource::kCorrection:
      return "correction";
    case DecisionSource::kTeacher:
      return "teacher";
    case DecisionSource::kDeadline:
      return "deadline";
  }
  return "unknown";
}

CorrectiveDecider::CorrectiveDecider(const DecisionConfig& config) : selectors_(config) {}

namespace {

std::string fixed3(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

}  // namespace

Decision CorrectiveDecider::decide(DecisionPoint point, const ObservedState& state,
                                   const CorrectionIndex* corrections) const {
  Decision decision;
  decision.point = point;
  if (point == DecisionPoint::kAction) {
    decision.hand_coded.action = selectors_.select_action(state);
  } else {
    decision.hand_coded.action = Action::kDribble;
    decision.hand_coded.slot = selectors_.select_dribble_slot(state);
  }
  decision.final_choice = decision.hand_coded;
  const double tau = config().tau;

  if (corrections != nullptr && corrections->point() == point) {
    decision.best_match = corrections->best_match(state);
  }
  if (!decision.best_match) {
    decision.reason = "no stored correction for this decision point; hand-coded choice";
    return decision;
  }
  const Match& match = *decision.best_match;
  if (match.similarity <= tau) {
    decision.reason = "best correction " + std::to_string(match.correction_id) + " has similarity " +
                      fixed3(match.similarity) + " <= tau " + fixed3(tau) +
                      "; hand-coded choice";
    return decision;
  }
  Choice replay = match.choice;
  if (point == DecisionPoint::kDribbleDirection) {
    replay.action = Action::kDribble;
    const int goal_curr = goal_slot(state, selectors_.fan(), config().goal_slot_rule);
    if (config().slot_replay == SlotReplay::kGoalRelative && goal_curr >= 0 &&
        match.stored_goal_slot >= 0) {
      replay.slot = std::clamp(replay.slot + goal_curr - match.stored_goal_slot, 0,
                               selectors_.fan().count() - 1);
    }
  }
  decision.final_choice = replay;
  decision.source = DecisionSource::kCorrection;
  decision.reason = "correction " + std::to_string(match.correction_id) + " has similarity " +
                    fixed3(match.similarity) + " > tau " + fixed3(tau) + "; replaced " +
                    describe(point, decision.hand_coded) + " with " + describe(point, replay);
  return decision;
}

}  // namespace cdemo::core
