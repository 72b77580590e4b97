#include "cdemo/store/conflict_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdemo/core/l1_scan.hpp"
#include "cdemo/core/selectors.hpp"

namespace cdemo::store {
namespace {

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

ConflictIndex::ConflictIndex(const core::DecisionConfig& config)
    : config_(validated(config)),
      fan_(config_.slot_count),
      similarity_(config_),
      max_difference_(max_difference_for(config_)) {
  for (auto& per_point : groups_) {
    per_point.resize(static_cast<std::size_t>(config_.slot_count) + 1);
    for (auto& group : per_point)
      group.columns.resize(static_cast<std::size_t>(config_.slot_count));
  }
}

void ConflictIndex::upsert(const core::Correction& correction) {
  erase(correction.id);
  const int point = correction.point == core::DecisionPoint::kAction ? 0 : 1;
  const int goal = core::goal_slot(correction.state, fan_, config_.goal_slot_rule);
  auto& group = groups_[static_cast<std::size_t>(point)][static_cast<std::size_t>(goal + 1)];
  for (std::size_t s = 0; s < group.columns.size(); ++s) {
    group.columns[s].push_back(correction.state.slot_dist[s]);
  }
  group.ids.push_back(correction.id);
  group.choices.push_back(correction.choice);
  if (correction.id >= where_.size()) where_.resize(correction.id + 1);
  where_[correction.id] =
      Where{static_cast<std::uint32_t>(group.ids.size() - 1), static_cast<std::uint8_t>(point),
            static_cast<std::uint8_t>(goal + 1), true};
  ++size_;
}

bool ConflictIndex::erase(std::uint64_t id) {
  if (id >= where_.size() || !where_[id].present) return false;
  const Where w = where_[id];
  auto& group = groups_[static_cast<std::size_t>(w.point)][static_cast<std::size_t>(w.group)];
  const std::size_t last = group.ids.size() - 1;
  if (w.row != last) {
    for (auto& column : group.columns) column[w.row] = column[last];
    group.ids[w.row] = group.ids[last];
    group.choices[w.row] = group.choices[last];
    where_[group.ids[w.row]].row = w.row;
  }
  for (auto& column : group.columns) column.pop_back();
  group.ids.pop_back();
  group.choices.pop_back();
  where_[id] = Where{};
  --size_;
  return true;
}

std::vector<std::uint64_t> ConflictIndex::conflicts(core::DecisionPoint point,
                                                    const core::ObservedState& state,
                                                    const core::Choice& choice,
                                                    std::uint64_t self_id) const {
  std::vector<std::uint64_t> out;
  const int n = fan_.count();
  const int goal_now = core::goal_slot(state, fan_, config_.goal_slot_rule);
  const auto& per_point = groups_[point == core::DecisionPoint::kAction ? 0 : 1];
  std::vector<std::uint32_t> candidates;
  std::vector<const float*> columns;
  std::vector<float> values;
  std::vector<float> stored(static_cast<std::size_t>(n));
  for (int g = 0; g <= n; ++g) {
    const Group& group = per_point[static_cast<std::size_t>(g)];
    if (group.ids.empty()) continue;
    const int goal_stored = g - 1;
    columns.clear();
    values.clear();
    auto pair = [&](int stored_slot, int current_slot) {
      columns.push_back(group.columns[static_cast<std::size_t>(stored_slot)].data());
      values.push_back(state.slot_dist[static_cast<std::size_t>(current_slot)]);
    };
    // The same pairing as StateSimilarity::difference.
    if (goal_now < 0 || goal_stored < 0) {
      for (int i = 0; i < n; ++i) pair(i, i);
    } else {
      for (int s1 = goal_now, s2 = goal_stored; s1 < n && s2 < n; ++s1, ++s2) pair(s2, s1);
      const int start = config_.goal_slot_counting == core::GoalSlotCounting::kOnce ? 1 : 0;
      for (int s1 = goal_now - start, s2 = goal_stored - start; s1 >= 0 && s2 >= 0; --s1, --s2) {
        pair(s2, s1);
      }
    }
    // Float sums of at most 64 terms below 4 m: 1e-3 m per pair is far above their error.
    const double bound =
        (max_difference_ + 1e-3) * static_cast<double>(std::max<std::size_t>(columns.size(), 1));
    candidates.clear();
    core::rows_within_l1(columns.data(), values.data(), columns.size(), group.ids.size(),
                         static_cast<float>(bound), candidates);
    for (const auto r : candidates) {
      if (group.choices[r] == choice || group.ids[r] == self_id) continue;
      for (std::size_t s = 0; s < stored.size(); ++s) stored[s] = group.columns[s][r];
      const double diff = similarity_.difference(state, goal_now, stored.data(), goal_stored);
      if (similarity_.similarity_from_difference(diff) > config_.tau) out.push_back(group.ids[r]);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace cdemo::store
