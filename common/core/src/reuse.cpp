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

CorrectionDatabase::CorrectionDatabase(const DecisionConfig& config)
    : action_(DecisionPoint::kAction, config),
      direction_(DecisionPoint::kDribbleDirection, config) {}

Result<void> CorrectionDatabase::apply(const Correction& correction) {
  CorrectionIndex& target = correction.point == DecisionPoint::kAction ? action_ : direction_;
  CorrectionIndex& other = correction.point == DecisionPoint::kAction ? direction_ : action_;
  if (!correction.live || correction.kind != CorrectionKind::kCorrection) {
    target.erase(correction.id);
    other.erase(correction.id);
    return ok_result();
  }
  auto result = target.upsert(correction);
  if (result) other.erase(correction.id);  // an id never lives in both
  return result;
}

bool CorrectionDatabase::erase(std::uint64_t id) {
  const bool a = action_.erase(id);
  const bool b = direction_.erase(id);
  return a || b;
}

void CorrectionDatabase::clear() {
  action_.clear();
  direction_.clear();
}

std::size_t CorrectionDatabase::size() const { return action_.size() + direction_.size(); }

std::size_t CorrectionDatabase::size(DecisionPoint point) const { return index(point).size(); }

const CorrectionIndex& CorrectionDatabase::index(DecisionPoint point) const {
  return point == DecisionPoint::kAction ? action_ : direction_;
}

std::optional<Match> CorrectionDatabase::best_match(DecisionPoint point,
                                                    const ObservedState& state) const {
  return index(point).best_match(state);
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
                                   const CorrectionLookup* corrections,
                                   const std::vector<std::uint64_t>* withheld) const {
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

  if (corrections != nullptr) decision.best_match = corrections->best_match(point, state);
  if (!decision.best_match) {
    decision.reason = "no stored correction for this decision point; hand-coded choice";
    return decision;
  }
  const Match& match = *decision.best_match;
  if (match.similarity <= tau) {
    decision.reason = "best correction " + std::to_string(match.correction_id) +
                      " has similarity " + fixed3(match.similarity) + " <= tau " + fixed3(tau) +
                      "; hand-coded choice";
    return decision;
  }
  if (withheld != nullptr &&
      std::find(withheld->begin(), withheld->end(), match.correction_id) != withheld->end()) {
    decision.reason = "correction " + std::to_string(match.correction_id) + " has similarity " +
                      fixed3(match.similarity) +
                      " but its kick fouled earlier in this trial (foul memory); hand-coded choice";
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

void TrialMemory::begin_trial() {
  cycle_.clear();
  withheld_.clear();
}

void TrialMemory::note(const Decision& decision) {
  if (decision.point == DecisionPoint::kAction) cycle_.clear();
  if (decision.source == DecisionSource::kCorrection && decision.best_match) {
    cycle_.push_back(decision.best_match->correction_id);
  }
}

void TrialMemory::on_foul() {
  for (auto id : cycle_) {
    if (std::find(withheld_.begin(), withheld_.end(), id) == withheld_.end()) {
      withheld_.push_back(id);
    }
  }
  cycle_.clear();
}

}  // namespace cdemo::core
