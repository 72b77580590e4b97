#include "cdemo/core/similarity.hpp"

#include <algorithm>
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

// diff is summed in float over |c - d| of float distances, in ascending slot order of
// the current state, the goal-slot pair again last when counted twice, and divided
// in double by the number of terms. CorrectionIndex sums the very same terms in the
// same order, so both give the same diff to the last bit and agree on every tie.
double StateSimilarity::difference(const ObservedState& current, const ObservedState& demo) const {
  const int goal_curr = goal_slot(current, fan_, config_.goal_slot_rule);
  const int goal_demo = goal_slot(demo, fan_, config_.goal_slot_rule);
  // Printed rule: with the current goal behind, compare slot by slot from the
  // rightmost. We do the same when the stored goal is behind (no goal slot to align).
  return difference(current, goal_curr, demo.slot_dist.data(), goal_demo);
}

double StateSimilarity::difference(const ObservedState& current, int goal_curr,
                                   const float* demo_slots, int goal_demo) const {
  if (goal_curr < 0 || goal_demo < 0) return plain_difference(current.slot_dist.data(), demo_slots);
  return aligned_difference(current.slot_dist.data(), demo_slots, goal_curr, goal_demo);
}

double StateSimilarity::plain_difference(const float* current, const float* demo) const {
  const auto n = static_cast<std::size_t>(fan_.count());
  float acc = 0.0F;
  for (std::size_t i = 0; i < n; ++i) acc += std::fabs(current[i] - demo[i]);
  return static_cast<double>(acc) / static_cast<double>(n);
}

// Algorithm 3's two loops walk up and down from the goal slots; together they visit
// every slot s1 of the current state that has a partner s1 - shift in the stored one,
// with the goal slot in both loops.
double StateSimilarity::aligned_difference(const float* current, const float* demo, int goal_curr,
                                           int goal_demo) const {
  const int n = fan_.count();
  const int shift = goal_curr - goal_demo;
  const auto term = [&](int s1) { return std::fabs(current[s1] - demo[s1 - shift]); };
  float acc = 0.0F;
  int num = 0;
  for (int s1 = std::max(0, shift); s1 <= std::min(n - 1, n - 1 + shift); ++s1, ++num)
    acc += term(s1);
  if (config_.goal_slot_counting == GoalSlotCounting::kTwice) {
    acc += term(goal_curr);
    ++num;
  }
  return static_cast<double>(acc) / num;
}

double StateSimilarity::similarity_from_difference(double diff) const {
  const double e = config_.exponent == SimilarityExponent::kSquared ? diff * diff : diff;
  return std::exp(-config_.k * e);
}

double StateSimilarity::similarity(const ObservedState& current, const ObservedState& demo) const {
  return similarity_from_difference(difference(current, demo));
}

}  // namespace cdemo::core
