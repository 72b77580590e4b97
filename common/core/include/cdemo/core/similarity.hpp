#pragma once

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/core/types.hpp"

namespace cdemo::core {

// Algorithm 3, the plain reference implementation: one pair of states at a time.
// CorrectionIndex computes the same figure for many stored states at once.
class StateSimilarity {
 public:
  explicit StateSimilarity(const DecisionConfig& config);

  // Mean absolute slot difference ("diff") after goal-slot alignment. Summed in float
  // exactly as CorrectionIndex sums it (see similarity.cpp), so the two agree exactly.
  [[nodiscard]] double difference(const ObservedState& current, const ObservedState& demo) const;
  // e^(-K diff^2) (or e^(-K diff) under SimilarityExponent::kLinear), in [0, 1].
  [[nodiscard]] double similarity(const ObservedState& current, const ObservedState& demo) const;
  [[nodiscard]] double similarity_from_difference(double diff) const;
  // The same difference against a stored state given only by its slot distances
  // (slot_count floats) and its goal slot (-1: none), as the store's compact live set
  // keeps it; `goal_curr` is goal_slot(current). Bit-for-bit the figure above.
  [[nodiscard]] double difference(const ObservedState& current, int goal_curr,
                                  const float* demo_slots, int goal_demo) const;

 private:
  [[nodiscard]] double plain_difference(const float* current, const float* demo) const;
  [[nodiscard]] double aligned_difference(const float* current, const float* demo, int goal_curr,
                                          int goal_demo) const;

  DecisionConfig config_;
  SlotFan fan_;
};

}  // namespace cdemo::core
