#pragma once

#include <optional>
#include <string>

#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/selectors.hpp"

namespace cdemo::core {

enum class DecisionSource { kHandCoded, kCorrection, kTeacher, kDeadline };

[[nodiscard]] std::string_view to_string(DecisionSource source);

struct Decision {
  DecisionPoint point = DecisionPoint::kAction;
  Choice hand_coded;
  std::optional<Match> best_match;
  Choice final_choice;
  DecisionSource source = DecisionSource::kHandCoded;
  std::string reason;
};

// The reuse rule of Section IV-B: the hand-coded choice, replaced by the most
// similar stored correction of the same decision point when its similarity is
// above tau.
class CorrectiveDecider {
 public:
  explicit CorrectiveDecider(const DecisionConfig& config);

  [[nodiscard]] Decision decide(DecisionPoint point, const ObservedState& state,
                                const CorrectionIndex* corrections) const;

  [[nodiscard]] const HandCodedSelectors& selectors() const { return selectors_; }
  [[nodiscard]] const DecisionConfig& config() const { return selectors_.config(); }

 private:
  HandCodedSelectors selectors_;
};

}  // namespace cdemo::core
