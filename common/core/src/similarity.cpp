#include "cdemo/core/similarity.hpp"

#include <cmath>

#include "cdemo/core/selectors.hpp"

namespace cdemo::core {
namespace {

DecisionConfig validated(const DecisionConfig& config) {
  config.validate();
  return config;
}

}  // namespace

StateSimilarity::StateSimilarity(const DecisionConfig& config)
    : config_(validated(config)), fan_(config_.slot_count) {}

double StateSimilarity::difference(const ObservedState& current, const ObservedState& demo) const {
  const int n = fan_.count();
  const auto& c = current.slot_dist;
  const auto& d = demo.slot_dist;
  const int goal_curr = goal_slot(current, fan_, config_.goal_slot_rule);
  const int goal_demo = goal_slot(demo, fan_, config_.goal_slot_rule);
  double diff = 0.0;
  // Printed rule: with the current goal behind, compare slot by slot from the
  // rightmost. We do the same when the stored goal is behind (no goal slot to align).
  if (goal_curr < 0 || goal_demo < 0) {
    for (int i = 0; i < n; ++i) {
      diff += std::abs(static_cast<double>(c[static_cast<std::size_t>(i)]) -
                       d[static_cast<std::size_t>(i)]);
    }
    return diff / n;
  }
  int num = 0;
  for (int s1 = goal_curr, s2 = goal_demo; s1 < n && s2 < n; ++s1, ++s2, ++num) {
    diff += std::abs(static_cast<double>(c[static_cast<std::size_t>(s1)]) -
                     d[static_cast<std::size_t>(s2)]);
  }
  for (int s1 = goal_curr, s2 = goal_demo; s1 >= 0 && s2 >= 0; --s1, --s2, ++num) {
    diff += std::abs(static_cast<double>(c[static_cast<std::size_t>(s1)]) -
                     d[static_cast<std::size_t>(s2)]);
  }
  if (config_.goal_slot_counting == GoalSlotCounting::kOnce) {
    diff -= std::abs(static_cast<double>(c[static_cast<std::size_t>(goal_curr)]) -
                     d[static_cast<std::size_t>(goal_demo)]);
    --num;
  }
  return diff / num;
}

double StateSimilarity::similarity_from_difference(double diff) const {
  const double e = config_.exponent == SimilarityExponent::kSquared ? diff * diff : diff;
  return std::exp(-config_.k * e);
}

double StateSimilarity::similarity(const ObservedState& current, const ObservedState& demo) const {
  return similarity_from_difference(difference(current, demo));
}

}  // namespace cdemo::core
