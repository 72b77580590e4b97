#include "cdemo/core/selectors.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace cdemo::core {
namespace {

DecisionConfig validated(DecisionConfig config) {
  config.validate();
  return config;
}

// Algorithm 2 with the goal behind: the edge slot whose centre is nearer the goal in
// angular distance, so that -pi and +pi (one direction) agree. The two edge centres
// are mirror images about the robot's axis, so the nearer one is on the goal's side:
// slot 0 for a bearing in (-pi, 0), N-1 for (0, pi). This sign test is exact, where
// subtracting wrapped angles in floating point can break the tie by an ulp. At +-pi
// the distances tie and the printed `<` gives N-1; a bearing past +-pi (float pi is
// above pi, and validate_state admits 1e-4 of slack) is +-pi.
int edge_slot_towards(float goal_angle, int n) {
  const bool on_the_tie = std::abs(static_cast<double>(goal_angle)) >= std::numbers::pi;
  return goal_angle < 0.0F && !on_the_tie ? 0 : n - 1;
}

}  // namespace

HandCodedSelectors::HandCodedSelectors(DecisionConfig config)
    : config_(validated(config)), fan_(config_.slot_count) {}

int goal_slot(const ObservedState& state, const SlotFan& fan, GoalSlotRule rule) {
  if (goal_behind(state.goal_angle)) return -1;
  if (rule == GoalSlotRule::kContainsGoalCentre) return fan.slot_of(state.goal_angle);
  std::vector<int> flagged;
  for (int i = 0; i < fan.count(); ++i) {
    if (state.goal_flags[static_cast<std::size_t>(i)] != 0) flagged.push_back(i);
  }
  if (flagged.empty()) return -1;
  // With an even count the lower (right) of the two middle slots is taken.
  return flagged[(flagged.size() - 1) / 2];
}

Action HandCodedSelectors::select_action(const ObservedState& state) const {
  if (goal_behind(state.goal_angle)) return Action::kDribble;
  const double goal_dist = state.goal_dist;
  for (int i = 0; i < fan_.count(); ++i) {
    if (state.goal_flags[static_cast<std::size_t>(i)] == 0) continue;
    // As printed, without an absolute value: only an obstacle nearer than the goal blocks.
    const double dist_diff = goal_dist - state.slot_dist[static_cast<std::size_t>(i)];
    if (dist_diff > config_.gamma * goal_dist) return Action::kDribble;
  }
  return Action::kShoot;
}

int HandCodedSelectors::select_dribble_slot(const ObservedState& state) const {
  const int n = fan_.count();
  if (goal_behind(state.goal_angle)) return edge_slot_towards(state.goal_angle, n);
  const auto& w = config_.neighbour_weights;
  double max_dist = 0.0;
  // The paper leaves maxSlot unset when no slot scores above zero; we go straight ahead.
  int max_slot = n / 2;
  for (int i = 1; i < n - 1; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double distance =
        w[0] * state.slot_dist[u - 1] + w[1] * state.slot_dist[u] + w[2] * state.slot_dist[u + 1];
    if (distance > max_dist) {  // strict: ties keep the rightmost (lowest index) slot
      max_dist = distance;
      max_slot = i;
    }
  }
  return max_slot;
}

namespace {

std::string metres(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f m", value);
  return buffer;
}

}  // namespace

std::string HandCodedSelectors::explain_action(const ObservedState& state) const {
  if (goal_behind(state.goal_angle)) return "goal behind the robot: dribble (Algorithm 1)";
  const double goal_dist = state.goal_dist;
  const double need = (1.0 - config_.gamma) * goal_dist;
  int flagged = 0;
  for (int i = 0; i < fan_.count(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (state.goal_flags[u] == 0) continue;
    ++flagged;
    if (goal_dist - state.slot_dist[u] > config_.gamma * goal_dist) {
      return "goal slot " + std::to_string(i) + " blocked at " + metres(state.slot_dist[u]) +
             " < " + metres(need) + " needed: dribble";
    }
  }
  if (flagged == 0) return "no slot sees the goal, none blocks it: shoot";
  return std::to_string(flagged) + " goal slots free to " + metres(need) + " or more: shoot";
}

std::string HandCodedSelectors::explain_dribble_slot(const ObservedState& state) const {
  const int n = fan_.count();
  if (goal_behind(state.goal_angle)) {
    return "goal behind: edge slot " + std::to_string(edge_slot_towards(state.goal_angle, n)) +
           " on the goal's side";
  }
  const int slot = select_dribble_slot(state);
  const auto& w = config_.neighbour_weights;
  const auto u = static_cast<std::size_t>(slot);
  if (slot <= 0 || slot >= n - 1) return "slot " + std::to_string(slot);
  const double score =
      w[0] * state.slot_dist[u - 1] + w[1] * state.slot_dist[u] + w[2] * state.slot_dist[u + 1];
  if (!(score > 0.0)) {
    return "no slot has free space: straight ahead, slot " + std::to_string(slot);
  }
  return "slot " + std::to_string(slot) + " has the most free space with its neighbours (" +
         metres(score) + "; slots 1-" + std::to_string(n - 2) + " only)";
}

}  // namespace cdemo::core
