#include "cdemo/store/conflict_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cdemo/core/l1_scan.hpp"
#include "cdemo/core/selectors.hpp"

namespace cdemo::store {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kTopCode = 254;  // codes 0..254 are grid points; 255 means infinity
// Splits of one leaf in a row that leave a child empty, before the split falls back to
// a data value (float regions cannot be halved forever).
constexpr int kMaxEmptySplits = 200;

core::DecisionConfig validated(const core::DecisionConfig& config) {
  config.validate();
  return config;
}

double max_difference_for(const core::DecisionConfig& config) {
  // similarity > tau  <=>  K * e < ln(1/tau), with e = diff^2 or diff.
  if (config.tau <= 0.0) return std::numeric_limits<double>::infinity();
  const double budget = std::log(1.0 / config.tau) / config.k;
  return config.exponent == core::SimilarityExponent::kSquared ? std::sqrt(budget) : budget;
}

}  // namespace

ConflictIndex::ConflictIndex(const core::DecisionConfig& config, std::size_t leaf_rows)
    : config_(validated(config)),
      fan_(config_.slot_count),
      similarity_(config_),
      max_difference_(max_difference_for(config_)),
      leaf_rows_(std::max<std::size_t>(leaf_rows, 2)),
      // Validated distances lie in [0, max_range (1 + 1e-6)]; the grid covers them.
      step_(static_cast<float>(config_.max_range_m * (1.0 + 1e-5)) / kTopCode),
      per_step_(1.0F / step_) {
  for (auto& per_point : groups_) per_point.resize(slots() + 1);
  for (int c = 0; c <= kTopCode; ++c) {
    lower_[static_cast<std::size_t>(c)] = static_cast<float>(c) * step_;
    upper_[static_cast<std::size_t>(c)] = static_cast<float>(c) * step_;
  }
  lower_[0] = -kInf;  // below the grid (never for a valid distance)
  lower_[255] = kInf;
  upper_[255] = kInf;
}

// The largest code whose value is at most v (0 for anything below the grid).
std::uint8_t ConflictIndex::code_below(float v) const {
  int c = std::clamp(static_cast<int>(v * per_step_), 1, kTopCode);
  while (c > 1 && lower_[static_cast<std::size_t>(c)] > v) --c;
  while (c < kTopCode && lower_[static_cast<std::size_t>(c) + 1] <= v) ++c;
  return static_cast<std::uint8_t>(lower_[static_cast<std::size_t>(c)] <= v ? c : 0);
}

// The smallest code whose value is at least v (255, infinity, above the grid).
std::uint8_t ConflictIndex::code_above(float v) const {
  int c = std::clamp(static_cast<int>(std::ceil(v * per_step_)), 0, kTopCode);
  while (c < kTopCode && upper_[static_cast<std::size_t>(c)] < v) ++c;
  while (c > 0 && upper_[static_cast<std::size_t>(c) - 1] >= v) --c;
  return static_cast<std::uint8_t>(upper_[static_cast<std::size_t>(c)] >= v ? c : 255);
}

std::uint32_t ConflictIndex::add_node(Group& group) const {
  group.nodes.emplace_back();
  group.boxes.insert(group.boxes.end(), slots(), std::uint8_t{255});  // lo: +inf, empty
  group.boxes.insert(group.boxes.end(), slots(), std::uint8_t{0});
  return static_cast<std::uint32_t>(group.nodes.size() - 1);
}

void ConflictIndex::make_root(Group& group) const {
  add_node(group);
  group.leaves.emplace_back();
  group.leaves.back().split_at = leaf_rows_;
}

void ConflictIndex::encode(const float* row, Codes& codes) const {
  for (std::size_t s = 0; s < slots(); ++s) {
    codes[s] = code_below(row[s]);
    codes[slots() + s] = code_above(row[s]);
  }
}

void ConflictIndex::widen(Group& group, std::uint32_t node, const Codes& codes) const {
  std::uint8_t* lo = group.boxes.data() + static_cast<std::size_t>(node) * 2 * slots();
  std::uint8_t* hi = lo + slots();
  for (std::size_t s = 0; s < slots(); ++s) {
    lo[s] = std::min(lo[s], codes[s]);
    hi[s] = std::max(hi[s], codes[slots() + s]);
  }
}

void ConflictIndex::append(Leaf& leaf, const float* row, std::uint64_t id) const {
  const std::size_t rows = leaf.rows();
  if (rows == leaf.capacity) {
    const std::size_t capacity = std::max<std::size_t>(8, 2 * leaf.capacity);
    std::vector<float> data(capacity * slots());
    for (std::size_t s = 0; s < slots(); ++s)
      std::copy_n(leaf.column(s), rows, data.data() + s * capacity);
    leaf.data = std::move(data);
    leaf.capacity = capacity;
  }
  for (std::size_t s = 0; s < slots(); ++s) leaf.column(s)[rows] = row[s];
  leaf.ids.push_back(id);
}

std::size_t ConflictIndex::group_for(std::vector<Group>& choices,
                                     const core::Choice& choice) const {
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i].choice == choice) return i;
  }
  // A validated choice is shoot, or dribble to one of slot_count slots (or straight
  // ahead): a handful per goal slot, and the index must fit Where::choice.
  if (choices.size() > std::numeric_limits<std::uint8_t>::max()) {
    throw std::length_error("ConflictIndex: more than 256 distinct choices");
  }
  choices.emplace_back();
  choices.back().choice = choice;
  make_root(choices.back());
  return choices.size() - 1;
}

void ConflictIndex::upsert(const core::Correction& correction) {
  erase(correction.id);
  const int point = correction.point == core::DecisionPoint::kAction ? 0 : 1;
  const int goal = core::goal_slot(correction.state, fan_, config_.goal_slot_rule);
  auto& choices = groups_[static_cast<std::size_t>(point)][static_cast<std::size_t>(goal + 1)];
  const std::size_t choice = group_for(choices, correction.choice);
  Group& group = choices[choice];
  Region region{};
  for (std::size_t s = 0; s < slots(); ++s) region[2 * s + 1] = upper_[kTopCode];
  const float* row = correction.state.slot_dist.data();
  Codes codes;
  encode(row, codes);
  std::uint32_t node = 0;
  for (;;) {
    widen(group, node, codes);
    const Node& n = group.nodes[node];
    if (n.first_child < 0) break;
    const bool left = row[n.split_slot] < n.split_value;
    region[2 * n.split_slot + (left ? 1 : 0)] = n.split_value;
    node = static_cast<std::uint32_t>(n.first_child) + (left ? 0 : 1);
  }
  const std::uint32_t leaf_index = group.nodes[node].leaf;
  Leaf& leaf = group.leaves[leaf_index];
  append(leaf, row, correction.id);
  if (correction.id >= where_.size()) where_.resize(correction.id + 1);
  where_[correction.id] = Where{leaf_index,
                                static_cast<std::uint32_t>(leaf.rows() - 1),
                                static_cast<std::uint8_t>(point),
                                static_cast<std::uint8_t>(goal + 1),
                                static_cast<std::uint8_t>(choice),
                                true};
  ++size_;
  if (leaf.rows() >= leaf.split_at) split(group, node, region);
}

// Picks a slot to halve. Among the slots whose region midpoint leaves at least a
// quarter of the rows on each side, the widest region (so a cell is cut in every slot
// before any slot is cut twice: boxes close to cubes bound the L1 sum best); else the
// most even division; else, when the rows sit in one half of every slot they differ in,
// the slot where they spread most is halved anyway, leaving one child empty. The tree
// stays a partition of fixed halvings of [0, max_range], so its shape does not follow
// the order of insertion. False if all rows are equal (nothing to split).
bool ConflictIndex::choose_split(const Leaf& leaf, const Region& region, std::uint32_t& slot,
                                 float& value) const {
  const std::size_t rows = leaf.rows();
  int best_tier = -1;
  float best_score = 0.0F;
  for (std::size_t s = 0; s < slots(); ++s) {
    const float* column = leaf.column(s);
    const auto [lo, hi] = std::minmax_element(column, column + rows);
    if (!(*lo < *hi)) continue;
    const float r_lo = region[2 * s];
    const float r_hi = region[2 * s + 1];
    const float mid = r_lo + 0.5F * (r_hi - r_lo);
    const bool halvable = r_lo < mid && mid < r_hi;
    const auto left = static_cast<std::size_t>(
        std::count_if(column, column + rows, [mid](float v) { return v < mid; }));
    const std::size_t balance = halvable ? std::min(left, rows - left) : 0;
    const int tier = 4 * balance >= rows ? 2 : balance > 0 ? 1 : 0;
    const float score = tier == 2   ? r_hi - r_lo
                        : tier == 1 ? static_cast<float>(balance)
                                    : (*hi - *lo) / std::max(r_hi - r_lo, 1e-30F);
    if (tier > best_tier || (tier == best_tier && score > best_score)) {
      slot = static_cast<std::uint32_t>(s);
      // A region too narrow to halve in float: split at the largest value instead.
      value = halvable ? mid : *hi;
      best_tier = tier;
      best_score = score;
    }
  }
  return best_tier >= 0;
}

void ConflictIndex::split(Group& group, std::uint32_t node, const Region& start) {
  Region region = start;
  std::vector<float> row(slots());
  Codes codes;
  for (int round = 0;; ++round) {
    const std::uint32_t old_index = group.nodes[node].leaf;
    std::uint32_t slot = 0;
    float value = 0.0F;
    if (!choose_split(group.leaves[old_index], region, slot, value)) {
      // Identical rows cannot be told apart: let the leaf grow, try again at twice.
      auto& leaf = group.leaves[old_index];
      leaf.split_at = 2 * leaf.rows();
      return;
    }
    if (round >= kMaxEmptySplits) {
      const Leaf& leaf = group.leaves[old_index];
      value = *std::max_element(leaf.column(slot), leaf.column(slot) + leaf.rows());
    }
    const std::uint32_t left_node = add_node(group);
    const std::uint32_t right_node = add_node(group);
    const auto new_index = static_cast<std::uint32_t>(group.leaves.size());
    group.leaves.emplace_back();
    Leaf& old_leaf = group.leaves[old_index];
    Leaf& new_leaf = group.leaves[new_index];
    new_leaf.split_at = leaf_rows_;
    old_leaf.split_at = leaf_rows_;
    group.nodes[node] = Node{static_cast<std::int32_t>(left_node), 0, slot, value};
    group.nodes[left_node].leaf = old_index;
    group.nodes[right_node].leaf = new_index;
    std::size_t kept = 0;
    for (std::size_t r = 0; r < old_leaf.rows(); ++r) {
      for (std::size_t s = 0; s < slots(); ++s) row[s] = old_leaf.column(s)[r];
      const std::uint64_t id = old_leaf.ids[r];
      encode(row.data(), codes);
      if (row[slot] < value) {
        for (std::size_t s = 0; s < slots(); ++s) old_leaf.column(s)[kept] = row[s];
        old_leaf.ids[kept] = id;
        where_[id].row = static_cast<std::uint32_t>(kept++);
        widen(group, left_node, codes);
      } else {
        append(new_leaf, row.data(), id);
        where_[id].leaf = new_index;
        where_[id].row = static_cast<std::uint32_t>(new_leaf.rows() - 1);
        widen(group, right_node, codes);
      }
    }
    old_leaf.ids.resize(kept);
    // Both children under the limit: done. Otherwise one is empty; halve the full one.
    if (kept > 0 && new_leaf.rows() > 0) return;
    const bool full_left = kept > 0;
    region[2 * slot + (full_left ? 1 : 0)] = value;
    node = full_left ? left_node : right_node;
  }
}

bool ConflictIndex::erase(std::uint64_t id) {
  if (id >= where_.size() || !where_[id].present) return false;
  const Where w = where_[id];
  auto& group = groups_[static_cast<std::size_t>(w.point)][static_cast<std::size_t>(w.goal)]
                       [static_cast<std::size_t>(w.choice)];
  Leaf& leaf = group.leaves[w.leaf];
  const std::size_t last = leaf.rows() - 1;
  if (w.row != last) {
    for (std::size_t s = 0; s < slots(); ++s) leaf.column(s)[w.row] = leaf.column(s)[last];
    leaf.ids[w.row] = leaf.ids[last];
    where_[leaf.ids[w.row]].row = w.row;
  }
  leaf.ids.pop_back();
  // The boxes above keep their extent: wider than needed is still a valid bound.
  where_[id] = Where{};
  --size_;
  return true;
}

// The same pairing as StateSimilarity::difference.
void ConflictIndex::pair_up(Pairing& pairing, const core::ObservedState& state, int goal_now,
                            int goal_stored) const {
  const int n = fan_.count();
  std::array<float, core::kMaxSlotCount> weight{};
  std::array<float, core::kMaxSlotCount> value{};
  auto pair = [&](int stored_slot, int current_slot) {
    const auto s = static_cast<std::size_t>(stored_slot);
    const float v = state.slot_dist[static_cast<std::size_t>(current_slot)];
    pairing.slots.push_back(static_cast<std::uint32_t>(s));
    pairing.values.push_back(v);
    weight[s] += 1.0F;
    value[s] = v;
  };
  if (goal_now < 0 || goal_stored < 0) {
    for (int i = 0; i < n; ++i) pair(i, i);
  } else {
    for (int s1 = goal_now, s2 = goal_stored; s1 < n && s2 < n; ++s1, ++s2) pair(s2, s1);
    const int start = config_.goal_slot_counting == core::GoalSlotCounting::kOnce ? 1 : 0;
    for (int s1 = goal_now - start, s2 = goal_stored - start; s1 >= 0 && s2 >= 0; --s1, --s2) {
      pair(s2, s1);
    }
  }
  pairing.weight = weight;
  pairing.value = value;
}

// For any row inside the node's box, sum over pairs of |value - x| is at least this:
// each pair's term is at least the value's distance to the box's interval. Codes are
// decoded as code * step (code 0 as 0, which no valid distance is below), the same
// floats the codes were rounded against; every slot is summed, unpaired ones with
// weight 0, so the loop has no branch and vectorises.
float ConflictIndex::lower_bound(const Group& group, std::uint32_t node,
                                 const Pairing& pairing) const {
  const std::uint8_t* lo = group.boxes.data() + static_cast<std::size_t>(node) * 2 * slots();
  const std::uint8_t* hi = lo + slots();
  float sum = 0.0F;
  for (std::size_t s = 0; s < slots(); ++s) {
    const float v = pairing.value[s];
    const float below = static_cast<float>(lo[s]) * step_ - v;
    const float above = v - static_cast<float>(hi[s]) * step_;
    sum += pairing.weight[s] * std::max(std::max(below, above), 0.0F);
  }
  return sum;
}

void ConflictIndex::scan_group(const Group& group, int goal_stored,
                               const core::ObservedState& state, int goal_now,
                               std::uint64_t self_id, std::vector<std::uint64_t>& out) const {
  Pairing pairing;
  pair_up(pairing, state, goal_now, goal_stored);
  // Float sums of at most 64 terms below 4 m: 1e-3 m per pair is far above their error,
  // both here and in the box bound, so neither can drop a row that truly conflicts.
  const double bound_d = (max_difference_ + 1e-3) *
                         static_cast<double>(std::max<std::size_t>(pairing.slots.size(), 1));
  const auto bound = static_cast<float>(bound_d);
  std::vector<const float*> columns(pairing.slots.size());
  std::vector<std::uint32_t> candidates;
  std::vector<float> stored(slots());
  // First the leaves whose boxes pass (the nodes are small and mostly in cache), then
  // their rows: a leaf and its columns are fetched from memory a few leaves ahead of
  // their scan, so the misses overlap instead of adding up.
  std::vector<std::uint32_t> stack{0};
  std::vector<std::uint32_t> survivors;
  while (!stack.empty()) {
    const std::uint32_t index = stack.back();
    stack.pop_back();
    if (lower_bound(group, index, pairing) > bound) continue;
    const Node& node = group.nodes[index];
    if (node.first_child < 0) {
      survivors.push_back(index);
      continue;
    }
    stack.push_back(static_cast<std::uint32_t>(node.first_child) + 1);
    stack.push_back(static_cast<std::uint32_t>(node.first_child));
  }
  constexpr std::size_t kLeafAhead = 8;
  constexpr std::size_t kDataAhead = 4;
  const std::size_t prefetched_columns = std::min<std::size_t>(columns.size(), 4);
  for (std::size_t i = 0; i < survivors.size(); ++i) {
    if (i + kLeafAhead < survivors.size())
      __builtin_prefetch(&group.leaves[group.nodes[survivors[i + kLeafAhead]].leaf]);
    if (i + kDataAhead < survivors.size()) {
      const Leaf& ahead = group.leaves[group.nodes[survivors[i + kDataAhead]].leaf];
      if (ahead.capacity > 0) {
        for (std::size_t p = 0; p < prefetched_columns; ++p)
          __builtin_prefetch(ahead.column(pairing.slots[p]));
      }
    }
    const Leaf& leaf = group.leaves[group.nodes[survivors[i]].leaf];
    if (leaf.rows() == 0) continue;
    for (std::size_t p = 0; p < columns.size(); ++p) columns[p] = leaf.column(pairing.slots[p]);
    candidates.clear();
    core::rows_within_l1(columns.data(), pairing.values.data(), columns.size(), leaf.rows(), bound,
                         candidates);
    for (const auto r : candidates) {
      if (leaf.ids[r] == self_id) continue;
      for (std::size_t s = 0; s < stored.size(); ++s) stored[s] = leaf.column(s)[r];
      const double diff = similarity_.difference(state, goal_now, stored.data(), goal_stored);
      if (similarity_.similarity_from_difference(diff) > config_.tau) out.push_back(leaf.ids[r]);
    }
  }
}

std::vector<std::uint64_t> ConflictIndex::conflicts(core::DecisionPoint point,
                                                    const core::ObservedState& state,
                                                    const core::Choice& choice,
                                                    std::uint64_t self_id) const {
  std::vector<std::uint64_t> out;
  const int goal_now = core::goal_slot(state, fan_, config_.goal_slot_rule);
  const auto& per_point = groups_[point == core::DecisionPoint::kAction ? 0 : 1];
  for (std::size_t g = 0; g < per_point.size(); ++g) {
    for (const Group& group : per_point[g]) {
      if (group.choice == choice) continue;  // the same choice never conflicts
      scan_group(group, static_cast<int>(g) - 1, state, goal_now, self_id, out);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace cdemo::store
