#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "cdemo/core/reuse.hpp"

namespace cdemo::core {

// Anything that can find, among the teacher's approvals of a decision point, the one
// closest to a state that approved another choice than a given one.
class ApprovalLookup {
 public:
  virtual ~ApprovalLookup() = default;
  // `choice` is compared on its action at kAction and on its slot at kDribbleDirection.
  // nullopt when no approval of another choice exists. An equal similarity goes to the
  // smallest id.
  [[nodiscard]] virtual std::optional<Match> nearest_disagreeing(DecisionPoint point,
                                                                 const ObservedState& state,
                                                                 const Choice& choice) const = 0;
};

// The live approvals of one robot (docs/store.md, "Approvals"), one CorrectionIndex per
// decision point and approved choice (the two actions; each dribble slot), so that the
// veto scans only the approvals of other choices, with the same lanes as the
// corrections' lookup. Applying a correction (kind kCorrection) or a retracted version
// only removes that id, so the store's mixed stream can be fed to it. Not thread-safe.
class ApprovalDatabase : public ApprovalLookup {
 public:
  explicit ApprovalDatabase(const DecisionConfig& config);

  // Adds, replaces or removes as above; an invalid approval is refused with the reason
  // and nothing changes.
  [[nodiscard]] Result<void> apply(const Correction& approval);
  bool erase(std::uint64_t id);
  void clear();
  [[nodiscard]] std::size_t size() const { return where_.size(); }
  [[nodiscard]] std::size_t size(DecisionPoint point) const;
  [[nodiscard]] std::optional<Match> nearest_disagreeing(DecisionPoint point,
                                                         const ObservedState& state,
                                                         const Choice& choice) const override;

 private:
  struct Bucket {
    DecisionPoint point = DecisionPoint::kAction;
    std::size_t index = 0;  // the action, or the slot
  };
  [[nodiscard]] std::vector<CorrectionIndex>& buckets(DecisionPoint point) {
    return point == DecisionPoint::kAction ? action_ : direction_;
  }
  [[nodiscard]] const std::vector<CorrectionIndex>& buckets(DecisionPoint point) const {
    return point == DecisionPoint::kAction ? action_ : direction_;
  }

  DecisionConfig config_;
  std::vector<CorrectionIndex> action_;     // [action]
  std::vector<CorrectionIndex> direction_;  // [slot]
  std::unordered_map<std::uint64_t, Bucket> where_;
};

// Beyond the paper (docs/algorithms.md, "Approvals as evidence"): each approval is the
// teacher saying "here the proposed choice is right", so it marks where a correction
// must not fire. The approval veto lets a correction the reuse rule chose fire only
// where it is strictly closer to the current state than the closest approval of the
// same decision point that approved another choice; otherwise the hand-coded choice
// stands. `approvals` null: the decision is returned as it is. Only a decision that
// replays a correction pays for the extra lookup, which reads only the approvals of
// other choices.
[[nodiscard]] Decision apply_approval_veto(Decision decision, const ObservedState& state,
                                           const ApprovalLookup* approvals);

}  // namespace cdemo::core
