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
// the rows are grouped by the stored state's goal slot, so that every row of a group
// lines up with the current state by the same shift, and each group stores its slot
// distances column by column (one float array per slot), rows in id order. Changes
// update the layout in place: an add with a new highest id (the store hands out ids
// in order) appends one float per column, so the first lookup after a change costs
// what any lookup costs.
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
  // id. Not thread-safe; const calls may run concurrently with each other.
  [[nodiscard]] std::optional<Match> best_match(const ObservedState& current) const;

  struct Best;  // the running best of a lookup

 private:
  // The rows of one goal slot, sorted by id.
  struct Group {
    std::vector<std::vector<float>> columns;  // [slot][row]
    std::vector<std::uint64_t> ids;           // [row], ascending
  };
  [[nodiscard]] Group& group_of(int goal_slot) {
    return groups_[static_cast<std::size_t>(goal_slot + 1)];
  }
  static void insert_row(Group& group, std::uint64_t id, const std::vector<float>& dist);
  // Overwrites the row of `id` if `group` holds it; false otherwise.
  static bool overwrite_row(Group& group, std::uint64_t id, const std::vector<float>& dist);
  static void erase_row(Group& group, std::uint64_t id);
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
  // The scan layout, kept up to date by every change.
  std::vector<Group> groups_;  // [goal slot + 1]; group 0 holds goal-behind rows
};

}  // namespace cdemo::core
