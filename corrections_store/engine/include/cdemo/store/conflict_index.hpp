#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/core/similarity.hpp"
#include "cdemo/core/types.hpp"

namespace cdemo::store {

// Finds the stored corrections that conflict with a new one: same decision point, a
// different choice, and Algorithm 3 similarity above tau. Rows are kept column by
// column per (point, stored goal slot) so that one query is a vectorised scan; the
// scan yields a float bound and every candidate is confirmed with StateSimilarity.
// Only what the check needs is kept (docs/store.md, "Memory"): the slot distances of
// a row live in its group's columns and its goal slot is its group, so a live
// correction costs about 4 * slot_count + 24 bytes. Ids index a flat table: they are
// the store's, dense from 1.
class ConflictIndex {
 public:
  // Throws ConfigError for an invalid configuration.
  explicit ConflictIndex(const core::DecisionConfig& config);

  // Adds or replaces (same id). The correction must be validated.
  void upsert(const core::Correction& correction);
  bool erase(std::uint64_t id);
  [[nodiscard]] std::size_t size() const { return size_; }

  // Ids (ascending) of stored corrections other than `self_id` that conflict.
  [[nodiscard]] std::vector<std::uint64_t> conflicts(core::DecisionPoint point,
                                                     const core::ObservedState& state,
                                                     const core::Choice& choice,
                                                     std::uint64_t self_id = 0) const;

 private:
  struct Group {
    std::vector<std::vector<float>> columns;  // [slot][row]
    std::vector<std::uint64_t> ids;
    std::vector<core::Choice> choices;
  };
  struct Where {
    std::uint32_t row = 0;
    std::uint8_t point = 0;
    std::uint8_t group = 0;
    bool present = false;
  };

  core::DecisionConfig config_;
  core::SlotFan fan_;
  core::StateSimilarity similarity_;
  double max_difference_;  // largest mean slot difference whose similarity is above tau
  std::array<std::vector<Group>, 2> groups_;  // [point][goal slot + 1]
  std::vector<Where> where_;                  // by id
  std::size_t size_ = 0;
};

}  // namespace cdemo::store
