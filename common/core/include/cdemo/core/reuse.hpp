#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cdemo/core/correction_index.hpp"
#include "cdemo/core/selectors.hpp"

namespace cdemo::core {

enum class DecisionSource { kHandCoded, kCorrection, kTeacher, kDeadline };

[[nodiscard]] std::string_view to_string(DecisionSource source);

// Anything that can find the stored correction most similar to a state.
class CorrectionLookup {
 public:
  virtual ~CorrectionLookup() = default;
  [[nodiscard]] virtual std::optional<Match> best_match(DecisionPoint point,
                                                        const ObservedState& state) const = 0;
};

// The correction database of one robot: one index per decision point. Retracted
// corrections (live == false) are removed. It holds corrections only: an approval
// (CorrectionKind::kApproval; core/approvals.hpp keeps those) is not a correction, so
// applying one only removes that id (ids are shared by both kinds and never change
// kind), and a mixed stream (the store's, a file) can be fed to it as it comes.
// Not thread-safe; wrap it for that.
class CorrectionDatabase : public CorrectionLookup {
 public:
  explicit CorrectionDatabase(const DecisionConfig& config);

  // Adds, replaces or (when !correction.live, or an approval) removes; an invalid
  // correction is refused with the reason and nothing changes.
  [[nodiscard]] Result<void> apply(const Correction& correction);
  bool erase(std::uint64_t id);
  void clear();
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t size(DecisionPoint point) const;
  [[nodiscard]] std::optional<Match> best_match(DecisionPoint point,
                                                const ObservedState& state) const override;
  [[nodiscard]] const CorrectionIndex& index(DecisionPoint point) const;

 private:
  CorrectionIndex action_;
  CorrectionIndex direction_;
};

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

  // `corrections` may be null (hand-coded only). The state must be validated.
  // `withheld` (may be null) lists corrections not to reuse now (TrialMemory): when
  // the best match is one of them the hand-coded choice stands.
  [[nodiscard]] Decision decide(DecisionPoint point, const ObservedState& state,
                                const CorrectionLookup* corrections,
                                const std::vector<std::uint64_t>* withheld = nullptr) const;

  [[nodiscard]] const HandCodedSelectors& selectors() const { return selectors_; }
  [[nodiscard]] const DecisionConfig& config() const { return selectors_.config(); }

 private:
  HandCodedSelectors selectors_;
};

// ReuseRule::foul_memory within one trial: which corrections carried out the current
// kick cycle (the action decision and its dribble direction), and which of them have
// fouled since the trial began.
class TrialMemory {
 public:
  void begin_trial();
  // Every decision of the trial, in order; an action decision starts a new cycle.
  void note(const Decision& decision);
  // The kick of the current cycle fouled: withhold the corrections it used.
  void on_foul();
  [[nodiscard]] const std::vector<std::uint64_t>& withheld() const { return withheld_; }

 private:
  std::vector<std::uint64_t> cycle_;
  std::vector<std::uint64_t> withheld_;
};

}  // namespace cdemo::core
