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
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__)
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
    : point_(point), config_(validated(config)), fan_(config_.slot_count) {}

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
  rows_[correction.id] = std::move(row);
  dirty_ = true;
  return ok_result();
}

bool CorrectionIndex::erase(std::uint64_t id) {
  if (rows_.erase(id) == 0) return false;
  dirty_ = true;
  return true;
}

void CorrectionIndex::clear() {
  rows_.clear();
  dirty_ = true;
}

void CorrectionIndex::rebuild() const {
  const auto n = static_cast<std::size_t>(fan_.count());
  std::vector<std::pair<int, std::uint64_t>> order;
  order.reserve(rows_.size());
  for (const auto& [id, row] : rows_) order.emplace_back(row.goal_slot + 1, id);
  std::sort(order.begin(), order.end());

  columns_.assign(n, std::vector<float>(order.size()));
  row_ids_.resize(order.size());
  groups_.assign(n + 1, Group{});
  for (std::size_t r = 0; r < order.size(); ++r) {
    const auto [group, id] = order[r];
    const Row& row = rows_.at(id);
    for (std::size_t s = 0; s < n; ++s) columns_[s][r] = row.dist[s];
    row_ids_[r] = id;
    auto& g = groups_[static_cast<std::size_t>(group)];
    if (g.end == g.begin) g.begin = r;
    g.end = r + 1;
  }
  dirty_ = false;
}

namespace {

struct Best {
  double diff = std::numeric_limits<double>::infinity();
  std::size_t row = 0;
  std::uint64_t id = std::numeric_limits<std::uint64_t>::max();
};

// Scans rows [begin, end) against `pairs` (column, value) pairs; diff = acc / divisor.
void scan_range(const std::vector<std::vector<float>>& columns, const std::size_t* column_of,
                const float* values, std::size_t pairs, double divisor, std::size_t begin,
                std::size_t end, const std::vector<std::uint64_t>& ids, Best& best) {
  if (begin >= end) return;
  std::array<const float*, kMaxPairs> cols{};
  for (std::size_t p = 0; p < pairs; ++p) cols[p] = columns[column_of[p]].data() + begin;
  const RowMin found = min_abs_diff(cols.data(), values, pairs, end - begin);
  const double diff = static_cast<double>(found.acc) / divisor;
  const std::uint64_t id = ids[begin + found.row];
  // Rows of a group are sorted by id, so the first minimum is the smallest id in it.
  if (diff < best.diff || (diff == best.diff && id < best.id))
    best = Best{diff, begin + found.row, id};
}

}  // namespace

std::optional<Match> CorrectionIndex::best_match(const ObservedState& current) const {
  if (rows_.empty()) return std::nullopt;
  if (dirty_) rebuild();
  const int n = fan_.count();
  const int goal_curr = goal_slot(current, fan_, config_.goal_slot_rule);

  std::array<std::size_t, kMaxPairs> column_of{};
  std::array<float, kMaxPairs> values{};
  Best best;

  // Unaligned comparison over all N slots, from the rightmost.
  auto plain = [&](std::size_t begin, std::size_t end) {
    if (begin >= end) return;
    for (int s = 0; s < n; ++s) {
      column_of[static_cast<std::size_t>(s)] = static_cast<std::size_t>(s);
      values[static_cast<std::size_t>(s)] = current.slot_dist[static_cast<std::size_t>(s)];
    }
    scan_range(columns_, column_of.data(), values.data(), static_cast<std::size_t>(n), n, begin,
               end, row_ids_, best);
  };

  if (goal_curr < 0) {
    plain(0, row_ids_.size());
  } else {
    plain(groups_[0].begin, groups_[0].end);
    for (int goal_demo = 0; goal_demo < n; ++goal_demo) {
      const Group& g = groups_[static_cast<std::size_t>(goal_demo + 1)];
      if (g.begin >= g.end) continue;
      // Slot s1 of the current state meets slot s1 - shift of the stored one.
      const int shift = goal_curr - goal_demo;
      const int lo = std::max(0, shift);
      const int hi = std::min(n - 1, n - 1 + shift);
      std::size_t pairs = 0;
      for (int s1 = lo; s1 <= hi; ++s1) {
        column_of[pairs] = static_cast<std::size_t>(s1 - shift);
        values[pairs] = current.slot_dist[static_cast<std::size_t>(s1)];
        ++pairs;
      }
      if (config_.goal_slot_counting == GoalSlotCounting::kTwice) {
        column_of[pairs] = static_cast<std::size_t>(goal_demo);
        values[pairs] = current.slot_dist[static_cast<std::size_t>(goal_curr)];
        ++pairs;
      }
      scan_range(columns_, column_of.data(), values.data(), pairs, static_cast<double>(pairs),
                 g.begin, g.end, row_ids_, best);
    }
  }

  const Row& row = rows_.at(best.id);
  const StateSimilarity similarity(config_);
  return Match{best.id, similarity.similarity_from_difference(best.diff), row.choice,
               row.goal_slot};
}

}  // namespace cdemo::core
