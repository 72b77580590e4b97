#include "cdemo/core/decision_config.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace cdemo::core {
namespace {

std::string shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

void DecisionConfig::validate() const {
  require(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1.0, "gamma",
          "must be in [0, 1], got " + std::to_string(gamma));
  require(std::isfinite(k) && k > 0.0, "k", "must be a positive number, got " + std::to_string(k));
  require(std::isfinite(tau) && tau >= 0.0 && tau <= 1.0, "tau",
          "must be in [0, 1], got " + std::to_string(tau));
  require(slot_count >= 3 && slot_count <= kMaxSlotCount, "slot_count",
          "must be between 3 and " + std::to_string(kMaxSlotCount) + ", got " +
              std::to_string(slot_count));
  require(std::isfinite(max_range_m) && max_range_m > 0.0 && max_range_m <= 20.0, "max_range_m",
          "must be in (0, 20] metres, got " + std::to_string(max_range_m));
  double weight_sum = 0.0;
  // Relative weights; bounded so that their sum cannot overflow to infinity (issue 26:
  // [1e308, ...] was accepted and changed the trial result).
  constexpr double kMaxWeight = 1e6;
  for (double w : neighbour_weights) {
    require(std::isfinite(w) && w >= 0.0 && w <= kMaxWeight, "neighbour_weights",
            "each weight must be in [0, 1e6] (they are relative), got " + shortest(w));
    weight_sum += w;
  }
  require(weight_sum > 0.0, "neighbour_weights", "at least one weight must be positive");
}

}  // namespace cdemo::core
