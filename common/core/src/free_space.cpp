#include "cdemo/core/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>

namespace cdemo::core {

SlotFan::SlotFan(int slot_count)
    : count_(slot_count), width_(std::numbers::pi / static_cast<double>(slot_count)) {
  if (slot_count < 3 || slot_count > kMaxSlotCount) {
    throw std::invalid_argument("SlotFan: slot_count must be in [3, " +
                                std::to_string(kMaxSlotCount) + "], got " +
                                std::to_string(slot_count));
  }
}

double SlotFan::lower_edge(int slot) const {
  return -std::numbers::pi / 2.0 + width_ * static_cast<double>(slot);
}

double SlotFan::centre(int slot) const { return lower_edge(slot) + width_ / 2.0; }

int SlotFan::slot_of(double bearing) const {
  if (bearing_behind(bearing)) return -1;
  // Within the edge slack the quotient can fall just outside [0, N): the edge slot.
  const int slot = static_cast<int>(std::floor((bearing + std::numbers::pi / 2.0) / width_));
  return std::clamp(slot, 0, count_ - 1);
}

bool bearing_behind(double bearing) {
  // Written so that NaN is behind too: it has no slot.
  return !(std::abs(bearing) <= std::numbers::pi / 2.0 + kFanEdgeSlack);
}

bool goal_behind(float goal_angle) { return bearing_behind(static_cast<double>(goal_angle)); }

Result<void> validate_state(const ObservedState& state, const DecisionConfig& config) {
  const auto n = static_cast<std::size_t>(config.slot_count);
  if (state.slot_dist.size() != n) {
    return Error{"slot_dist has " + std::to_string(state.slot_dist.size()) + " slots, expected " +
                 std::to_string(n)};
  }
  if (state.goal_flags.size() != n) {
    return Error{"goal_flags has " + std::to_string(state.goal_flags.size()) + " slots, expected " +
                 std::to_string(n)};
  }
  // A little slack so that a capped float distance is not refused for rounding.
  const double limit = config.max_range_m * (1.0 + 1e-6);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = state.slot_dist[i];
    // Built only for an error: this runs for every state a robot decides on.
    const auto where = [i] { return "slot_dist[" + std::to_string(i) + "]"; };
    if (std::isnan(d)) return Error{where() + " is NaN"};
    if (std::isinf(d)) return Error{where() + " is infinite"};
    if (d < 0.0F) return Error{where() + " is negative (" + std::to_string(d) + ")"};
    if (d > limit) {
      return Error{where() + " = " + std::to_string(d) + " exceeds max_range_m " +
                   std::to_string(config.max_range_m)};
    }
    if (state.goal_flags[i] > 1) {
      return Error{"goal_flags[" + std::to_string(i) + "] must be 0 or 1"};
    }
  }
  if (!std::isfinite(state.goal_angle) || state.goal_angle < -std::numbers::pi_v<float> - 1e-4F ||
      state.goal_angle > std::numbers::pi_v<float> + 1e-4F) {
    return Error{"goal_angle must be a finite bearing in [-pi, pi], got " +
                 std::to_string(state.goal_angle)};
  }
  if (!std::isfinite(state.goal_dist) || state.goal_dist < 0.0F) {
    return Error{"goal_dist must be finite and non-negative, got " +
                 std::to_string(state.goal_dist)};
  }
  // Negative only when an unsigned time of 2^63 or more was cast on the way in.
  if (state.time_ns < 0) {
    return Error{"time_ns must be in [0, " + std::to_string(INT64_MAX) + "], got " +
                 std::to_string(state.time_ns)};
  }
  return ok_result();
}

ObservedState make_open_state(const DecisionConfig& config, float goal_angle, float goal_dist) {
  ObservedState state;
  const auto n = static_cast<std::size_t>(config.slot_count);
  state.slot_dist.assign(n, static_cast<float>(config.max_range_m));
  state.goal_flags.assign(n, 0);
  state.goal_angle = goal_angle;
  state.goal_dist = goal_dist;
  const SlotFan fan(config.slot_count);
  const int slot = fan.slot_of(goal_angle);
  if (slot >= 0) state.goal_flags[static_cast<std::size_t>(slot)] = 1;
  return state;
}

}  // namespace cdemo::core
