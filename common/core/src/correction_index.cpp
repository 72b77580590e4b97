#include "cdemo/core/correction_index.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "cdemo/core/selectors.hpp"
#include "cdemo/core/similarity.hpp"
#include "lanes8.hpp"

namespace cdemo::core {
namespace {

// At most 2N column/value pairs: N aligned slots plus the doubled goal slot.
constexpr std::size_t kMaxPairs = 2 * static_cast<std::size_t>(kMaxSlotCount);

DecisionConfig validated(const DecisionConfig& config) {
  config.validate();
  return config;
}

using lanes8::Floats8;
using lanes8::Ints8;

struct RowMin {
  float acc = std::numeric_limits<float>::infinity();
  std::size_t row = 0;
};

// The one hot loop of the lookup: for rows [0, rows) returns the smallest
// sum_p |values[p] - columns[p][r]| and its first row. Eight rows at a time with the
// sums kept in a register across all pairs, and a per-lane running minimum, so every
// stored float is read exactly once. Cloned for AVX2; the same binary runs anywhere.
// Not under ASan or TSan: the ifunc resolver runs before the sanitizer is set up.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("avx2", "default")))
#endif
RowMin
min_abs_diff(const float* const* columns, const float* values, std::size_t pairs,
             std::size_t rows) {
  const float inf = std::numeric_limits<float>::infinity();
  Floats8 best = {inf, inf, inf, inf, inf, inf, inf, inf};
  Ints8 best_row = {0, 0, 0, 0, 0, 0, 0, 0};
  Ints8 row = {0, 1, 2, 3, 4, 5, 6, 7};
  const Ints8 eight = {8, 8, 8, 8, 8, 8, 8, 8};
  std::size_t r = 0;
  // Sixteen rows per pass, as two independent sums: each pair's value and column
  // pointer are loaded once for both, and the two chains of adds overlap. Each row
  // still adds its pairs in order, so its sum is the same to the bit.
  Floats8 best_hi = best;
  Ints8 best_row_hi = best_row;
  Ints8 row_hi = row + eight;
  const Ints8 sixteen = eight + eight;
  for (; r + 16 <= rows; r += 16) {
    Floats8 acc = {0, 0, 0, 0, 0, 0, 0, 0};
    Floats8 acc_hi = {0, 0, 0, 0, 0, 0, 0, 0};
    for (std::size_t p = 0; p < pairs; ++p) {
      lanes8::add_abs_diff(acc, values[p], columns[p] + r);
      lanes8::add_abs_diff(acc_hi, values[p], columns[p] + r + 8);
    }
    const Ints8 better = acc < best;
    best = better ? acc : best;
    best_row = better ? row : best_row;
    const Ints8 better_hi = acc_hi < best_hi;
    best_hi = better_hi ? acc_hi : best_hi;
    best_row_hi = better_hi ? row_hi : best_row_hi;
    row += sixteen;
    row_hi += sixteen;
  }
  // The upper half's minima into the lower's, the smaller row first on a tie.
  const Ints8 take_hi = (best_hi < best) | ((best_hi == best) & (best_row_hi < best_row));
  best = take_hi ? best_hi : best;
  best_row = take_hi ? best_row_hi : best_row;
  for (; r + 8 <= rows; r += 8) {
    Floats8 acc = {0, 0, 0, 0, 0, 0, 0, 0};
    for (std::size_t p = 0; p < pairs; ++p) lanes8::add_abs_diff(acc, values[p], columns[p] + r);
    const Ints8 better = acc < best;
    best = better ? acc : best;
    best_row = better ? row : best_row;
    row += eight;
  }
  RowMin out;
  for (int lane = 0; lane < 8; ++lane) {
    const auto lane_row = static_cast<std::size_t>(best_row[lane]);
    if (best[lane] < out.acc || (best[lane] == out.acc && lane_row < out.row)) {
      out.acc = best[lane];
      out.row = lane_row;
    }
  }
  for (; r < rows; ++r) {
    float acc = 0.0F;
    for (std::size_t p = 0; p < pairs; ++p) acc += std::fabs(values[p] - columns[p][r]);
    if (acc < out.acc) {
      out.acc = acc;
      out.row = r;
    }
  }
  return out;
}

}  // namespace

CorrectionIndex::CorrectionIndex(DecisionPoint point, const DecisionConfig& config)
    : point_(point), config_(validated(config)), fan_(config_.slot_count) {
  clear();
}

Result<void> CorrectionIndex::upsert(const Correction& correction) {
  if (correction.point != point_) {
    return Error{"correction " + std::to_string(correction.id) + " is for decision point '" +
                 std::string(to_string(correction.point)) + "', this index holds '" +
                 std::string(to_string(point_)) + "'"};
  }
  if (auto valid = validate_state(correction.state, config_); !valid) {
    return Error{"correction " + std::to_string(correction.id) + ": " + valid.error().message};
  }
  if (point_ == DecisionPoint::kDribbleDirection &&
      (correction.choice.slot < 0 || correction.choice.slot >= fan_.count())) {
    return Error{"correction " + std::to_string(correction.id) + ": slot " +
                 std::to_string(correction.choice.slot) + " is outside [0, " +
                 std::to_string(fan_.count() - 1) + "]"};
  }
  Row row;
  row.dist = correction.state.slot_dist;
  row.goal_slot = goal_slot(correction.state, fan_, config_.goal_slot_rule);
  row.choice = correction.choice;
  auto existing = rows_.find(correction.id);
  const bool same_group = existing != rows_.end() && existing->second.goal_slot == row.goal_slot;
  if (!same_group || !overwrite_row(group_of(row.goal_slot), correction.id, row.dist)) {
    if (existing != rows_.end()) erase_row(group_of(existing->second.goal_slot), correction.id);
    insert_row(group_of(row.goal_slot), correction.id, row.dist);
  }
  rows_[correction.id] = std::move(row);
  return ok_result();
}

bool CorrectionIndex::erase(std::uint64_t id) {
  const auto it = rows_.find(id);
  if (it == rows_.end()) return false;
  erase_row(group_of(it->second.goal_slot), id);
  rows_.erase(it);
  return true;
}

void CorrectionIndex::clear() {
  rows_.clear();
  const auto n = static_cast<std::size_t>(fan_.count());
  groups_.assign(n + 1, Group{std::vector<std::vector<float>>(n), {}});
}

void CorrectionIndex::insert_row(Group& group, std::uint64_t id, const std::vector<float>& dist) {
  // Ids come in ascending order from the store, so this is almost always an append.
  const auto at = std::lower_bound(group.ids.begin(), group.ids.end(), id);
  const auto row = at - group.ids.begin();
  group.ids.insert(at, id);
  for (std::size_t s = 0; s < group.columns.size(); ++s) {
    auto& column = group.columns[s];
    column.insert(column.begin() + row, dist[s]);
  }
}

bool CorrectionIndex::overwrite_row(Group& group, std::uint64_t id,
                                    const std::vector<float>& dist) {
  const auto at = std::lower_bound(group.ids.begin(), group.ids.end(), id);
  if (at == group.ids.end() || *at != id) return false;
  const auto row = static_cast<std::size_t>(at - group.ids.begin());
  for (std::size_t s = 0; s < group.columns.size(); ++s) group.columns[s][row] = dist[s];
  return true;
}

void CorrectionIndex::erase_row(Group& group, std::uint64_t id) {
  const auto at = std::lower_bound(group.ids.begin(), group.ids.end(), id);
  if (at == group.ids.end() || *at != id) return;
  const auto row = at - group.ids.begin();
  group.ids.erase(at);
  for (auto& column : group.columns) column.erase(column.begin() + row);
}

struct CorrectionIndex::Best {
  double diff = std::numeric_limits<double>::infinity();
  std::size_t row = 0;
  std::uint64_t id = std::numeric_limits<std::uint64_t>::max();
};

namespace {

// Scans every row of a group against `pairs` (column, value) pairs; diff = acc / divisor.
void scan_rows(const std::vector<std::vector<float>>& columns, const std::size_t* column_of,
               const float* values, std::size_t pairs, double divisor,
               const std::vector<std::uint64_t>& ids, CorrectionIndex::Best& best) {
  if (ids.empty()) return;
  std::array<const float*, kMaxPairs> cols;  // only the first `pairs` are read
  for (std::size_t p = 0; p < pairs; ++p) cols[p] = columns[column_of[p]].data();
  const RowMin found = min_abs_diff(cols.data(), values, pairs, ids.size());
  const double diff = static_cast<double>(found.acc) / divisor;
  const std::uint64_t id = ids[found.row];
  // Rows of a group are sorted by id, so the first minimum is the smallest id in it.
  if (diff < best.diff || (diff == best.diff && id < best.id))
    best = CorrectionIndex::Best{diff, found.row, id};
}

}  // namespace

std::optional<Match> CorrectionIndex::best_match(const ObservedState& current) const {
  if (rows_.empty()) return std::nullopt;
  const int n = fan_.count();
  const int goal_curr = goal_slot(current, fan_, config_.goal_slot_rule);
  Best best;
  // One scan per group, even when every group is compared plainly: the first minimum
  // of a scan is the smallest id only within a group (rows are sorted by group, then
  // id), and ties between groups are settled on the id in scan_range.
  for (int g = 0; g <= n; ++g) {
    const Group& group = groups_[static_cast<std::size_t>(g)];
    const int goal_demo = g - 1;
    if (goal_curr < 0 || goal_demo < 0) {
      scan_plain(current, group, best);
    } else {
      scan_aligned(current, goal_curr, goal_demo, group, best);
    }
  }
  const Row& row = rows_.at(best.id);
  const StateSimilarity similarity(config_);
  return Match{best.id, similarity.similarity_from_difference(best.diff), row.choice,
               row.goal_slot};
}

// Unaligned comparison over all N slots, from the rightmost.
void CorrectionIndex::scan_plain(const ObservedState& current, const Group& group,
                                 Best& best) const {
  if (group.ids.empty()) return;
  const auto n = static_cast<std::size_t>(fan_.count());
  std::array<std::size_t, kMaxPairs> column_of;  // only the first n are read
  for (std::size_t s = 0; s < n; ++s) column_of[s] = s;
  scan_rows(group.columns, column_of.data(), current.slot_dist.data(), n, static_cast<double>(n),
            group.ids, best);
}

// The pairs of StateSimilarity::difference, in its order: slot s1 of the current
// state meets slot s1 - shift of the stored one, then the goal slots again.
void CorrectionIndex::scan_aligned(const ObservedState& current, int goal_curr, int goal_demo,
                                   const Group& group, Best& best) const {
  if (group.ids.empty()) return;
  const int n = fan_.count();
  const int shift = goal_curr - goal_demo;
  // Only the first `pairs` entries are read; left uninitialised for the 1k lookup.
  std::array<std::size_t, kMaxPairs> column_of;
  std::array<float, kMaxPairs> values;
  std::size_t pairs = 0;
  auto pair = [&](int s1) {
    column_of[pairs] = static_cast<std::size_t>(s1 - shift);
    values[pairs] = current.slot_dist[static_cast<std::size_t>(s1)];
    ++pairs;
  };
  for (int s1 = std::max(0, shift); s1 <= std::min(n - 1, n - 1 + shift); ++s1) pair(s1);
  if (config_.goal_slot_counting == GoalSlotCounting::kTwice) pair(goal_curr);
  scan_rows(group.columns, column_of.data(), values.data(), pairs, static_cast<double>(pairs),
            group.ids, best);
}

}  // namespace cdemo::core
