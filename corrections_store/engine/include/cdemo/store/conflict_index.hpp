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
// different choice, and Algorithm 3 similarity above tau.
//
// Rows are grouped by (point, stored goal slot, choice): rows of the query's own choice
// cannot conflict with it, so their groups are not read at all. Within a group they sit
// in the leaves of a binary space partition over the slot distances (each split halves
// its node's region of [0, max_range] in one slot). Every node keeps the bounding box of the rows
// ever put under it. A query knows, per group, which stored slot pairs with which of
// its own slot distances and how often (the goal pair twice under kTwice), so a box
// gives a lower bound on the L1 sum of every row under it; a subtree whose bound is
// above the threshold is skipped unread. A surviving leaf is a column-wise vectorised
// scan (core::rows_within_l1), and every candidate is confirmed with StateSimilarity.
// The pruning only drops rows whose similarity cannot exceed tau, so the answers are
// exactly those of the plain scan (docs/store.md, "Conflicts"). Splits depend on the
// region, not on the insertion order, so sorted or clustered input does not make a
// chain; identical rows that cannot be separated stay in one (larger) leaf.
//
// Only what the check needs is kept (docs/store.md, "Memory"): a row's slot distances
// live in its leaf's columns and its goal slot is its group. Ids index a flat table:
// they are the store's, dense from 1.
class ConflictIndex {
 public:
  // Rows per leaf before it splits; tests use small leaves to exercise the tree.
  static constexpr std::size_t kLeafRows = 256;

  // Throws ConfigError for an invalid configuration.
  explicit ConflictIndex(const core::DecisionConfig& config, std::size_t leaf_rows = kLeafRows);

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
  // One block per leaf, column by column with a stride of `capacity` floats, so a
  // leaf's scan reads one allocation.
  struct Leaf {
    std::vector<float> data;  // [slot][capacity]
    std::vector<std::uint64_t> ids;
    std::size_t capacity = 0;
    std::size_t split_at = 0;  // rows at which the next split is tried
    [[nodiscard]] std::size_t rows() const { return ids.size(); }
    [[nodiscard]] const float* column(std::size_t slot) const {
      return data.data() + slot * capacity;
    }
    [[nodiscard]] float* column(std::size_t slot) { return data.data() + slot * capacity; }
  };
  struct Node {
    std::int32_t first_child = -1;  // children first_child, first_child + 1; -1: a leaf
    std::uint32_t leaf = 0;         // a leaf's index in Group::leaves
    std::uint32_t split_slot = 0;   // rows with slot_dist[split_slot] < split_value go left
    float split_value = 0.0F;
  };
  // Boxes are kept as one byte per bound on a grid of 254 steps over the range, rounded
  // outwards (a box can only be wider than its rows): 2 x slot_count bytes per node, so
  // the nodes a query walks stay in cache.
  struct Group {
    core::Choice choice;              // of every row in it
    std::vector<Node> nodes;          // [0] is the root once the group has had a row
    std::vector<std::uint8_t> boxes;  // [node][lo of each slot, then hi of each slot]
    std::vector<Leaf> leaves;
  };
  struct Where {
    std::uint32_t leaf = 0;
    std::uint32_t row = 0;
    std::uint8_t point = 0;
    std::uint8_t goal = 0;    // stored goal slot + 1
    std::uint8_t choice = 0;  // the group's index among its goal's choices
    bool present = false;
  };
  // A query's view of one group: for each stored slot, how many times it is paired
  // (0, 1 or 2) and with which of the query's distances.
  struct Pairing {
    std::vector<std::uint32_t> slots;  // stored slot of each pair, in summation order
    std::vector<float> values;         // the query's distance of each pair
    // The same pairs by stored slot: how often it is paired (0, 1, 2), the distance.
    std::array<float, core::kMaxSlotCount> weight{};
    std::array<float, core::kMaxSlotCount> value{};
  };
  using Region = std::array<float, 2 * core::kMaxSlotCount>;  // [slot][lo, hi]

  [[nodiscard]] std::size_t slots() const { return static_cast<std::size_t>(config_.slot_count); }
  void make_root(Group& group) const;
  std::uint32_t add_node(Group& group) const;
  // A row's grid codes: the lower code of each slot, then the upper one.
  using Codes = std::array<std::uint8_t, 2 * core::kMaxSlotCount>;
  void encode(const float* row, Codes& codes) const;
  void widen(Group& group, std::uint32_t node, const Codes& codes) const;
  [[nodiscard]] std::uint8_t code_below(float v) const;
  [[nodiscard]] std::uint8_t code_above(float v) const;
  void append(Leaf& leaf, const float* row, std::uint64_t id) const;
  // The group of rows with this choice, made on first use; its index in `choices`.
  std::size_t group_for(std::vector<Group>& choices, const core::Choice& choice) const;
  void split(Group& group, std::uint32_t node, const Region& region);
  [[nodiscard]] bool choose_split(const Leaf& leaf, const Region& region, std::uint32_t& slot,
                                  float& value) const;
  void pair_up(Pairing& pairing, const core::ObservedState& state, int goal_now,
               int goal_stored) const;
  [[nodiscard]] float lower_bound(const Group& group, std::uint32_t node,
                                  const Pairing& pairing) const;
  void scan_group(const Group& group, int goal_stored, const core::ObservedState& state,
                  int goal_now, std::uint64_t self_id, std::vector<std::uint64_t>& out) const;

  core::DecisionConfig config_;
  core::SlotFan fan_;
  core::StateSimilarity similarity_;
  double max_difference_;  // largest mean slot difference whose similarity is above tau
  std::size_t leaf_rows_;
  float step_;  // the box grid
  float per_step_;
  std::array<float, 256> lower_{};  // a lower bound's value by code; 255: +inf (empty)
  std::array<float, 256> upper_{};  // an upper bound's value by code; 255: +inf
  // [point][goal slot + 1][one group per choice, in order of first use]
  std::array<std::vector<std::vector<Group>>, 2> groups_;
  std::vector<Where> where_;  // by id
  std::size_t size_ = 0;
};

}  // namespace cdemo::store
