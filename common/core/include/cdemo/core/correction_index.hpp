#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/free_space.hpp"
#include "cdemo/core/types.hpp"

namespace cdemo::core {

struct Match {
  std::uint64_t correction_id = 0;
  double similarity = 0.0;
  Choice choice;
  int stored_goal_slot = -1;  // goal slot of the stored state, -1 if its goal was behind
};

// The live correction set of one decision point, laid out for a fast best-match scan:
// slot distances are stored column by column (one float array per slot), with the
// rows grouped by the stored state's goal slot so that every row of a group lines up
// with the current state by the same shift.
class CorrectionIndex {
 public:
  // Throws ConfigError if the configuration is invalid.
  CorrectionIndex(DecisionPoint point, const DecisionConfig& config);

  // Adds or replaces (same id) a correction. The state must pass validate_state and
  // the point must match this index; otherwise an error says why and nothing changes.
  [[nodiscard]] Result<void> upsert(const Correction& correction);
  // Removes the correction; false if it was not there.
  bool erase(std::uint64_t id);
  void clear();

  [[nodiscard]] std::size_t size() const { return rows_.size(); }
  [[nodiscard]] bool empty() const { return rows_.empty(); }
  [[nodiscard]] DecisionPoint point() const { return point_; }

  // The stored correction most similar to `current` (validated), or nullopt when
  // the index is empty. It has the smallest StateSimilarity::difference (the same
  // value to the last bit), and an equal difference goes to the smallest correction
  // id. Not thread-safe: the scan layout is rebuilt lazily on the first lookup after
  // a change.
  [[nodiscard]] std::optional<Match> best_match(const ObservedState& current) const;

  struct Best;  // the running best of a lookup

 private:
  struct Group {
    std::size_t begin = 0;  // row range in the columns
    std::size_t end = 0;
  };
  void rebuild() const;
  void scan_plain(const ObservedState& current, const Group& group, Best& best) const;
  void scan_aligned(const ObservedState& current, int goal_curr, int goal_demo, const Group& group,
                    Best& best) const;

  DecisionPoint point_;
  DecisionConfig config_;
  SlotFan fan_;
  // Authoritative rows, keyed by id.
  struct Row {
    std::vector<float> dist;
    int goal_slot = -1;
    Choice choice;
  };
  std::unordered_map<std::uint64_t, Row> rows_;
  // Derived scan layout, rebuilt lazily after changes.
  mutable bool dirty_ = true;
  mutable std::vector<std::vector<float>> columns_;  // [slot][row]
  mutable std::vector<std::uint64_t> row_ids_;
  mutable std::vector<Group> groups_;  // [goal slot + 1]; group 0 holds goal-behind rows
};

}  // namespace cdemo::core
