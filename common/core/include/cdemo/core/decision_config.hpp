#pragma once

#include <array>
#include <stdexcept>
#include <string>

namespace cdemo::core {

// Where the paper is ambiguous each reading is an option; docs/algorithms.md explains.

// Text: e^(-K*diff). Algorithm 3: e^(-K*diff^2).
enum class SimilarityExponent { kSquared, kLinear };
// Algorithm 3's two loops both start at the goal slot, so it is counted twice.
enum class GoalSlotCounting { kTwice, kOnce };
// Which slot is "the slot pointing towards the center of the goal".
enum class GoalSlotRule {
  kContainsGoalCentre,  // the slot whose sector contains the goal-centre bearing
  kMiddleFlagged,       // the middle one of the slots flagged as goal
};
// How a stored dribble slot is replayed in a state whose goal slot differs.
enum class SlotReplay {
  kAbsolute,      // the stored slot index as it is
  kGoalRelative,  // shifted by the difference of the two goal slots
};

// Thrown for an invalid configuration value; key() names the offending key.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(std::string key, const std::string& reason)
      : std::invalid_argument(key + ": " + reason), key_(std::move(key)) {}
  [[nodiscard]] const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Throws ConfigError(key, reason) unless `condition`: the check every validate() of
// the decision core, vision and the renderer makes (it was written out seven times).
inline void require(bool condition, const char* key, const std::string& reason) {
  if (!condition) throw ConfigError(key, reason);
}

// Options beyond the paper's reuse rule (docs/algorithms.md, "Beyond the paper"). The
// defaults are the paper's rule, so a default DecisionConfig reuses as Section IV-B.
struct ReuseRule {
  // Within one trial, a correction whose kick fouled (the referee put the ball back)
  // is not reused again: after a foul the ball goes back to where the same state, and
  // so the same correction, would recur.
  bool foul_memory = false;
};

// Parameters of the decision core, with the paper's defaults.
struct DecisionConfig {
  double gamma = 0.5;        // Algorithm 1: fraction of goal distance that must be free
  double k = 5.0;            // Algorithm 3: similarity shaping coefficient
  double tau = 0.9;          // reuse threshold: apply a correction if similarity > tau
  int slot_count = 15;       // N; 180 degrees / N per slot
  double max_range_m = 4.0;  // free-space distances are capped here
  std::array<double, 3> neighbour_weights = {0.25, 0.5, 0.25};  // Algorithm 2
  SimilarityExponent exponent = SimilarityExponent::kSquared;
  GoalSlotCounting goal_slot_counting = GoalSlotCounting::kTwice;
  GoalSlotRule goal_slot_rule = GoalSlotRule::kContainsGoalCentre;
  SlotReplay slot_replay = SlotReplay::kAbsolute;
  ReuseRule reuse;

  // Throws ConfigError naming the first invalid key.
  void validate() const;
};

inline constexpr int kMaxSlotCount = 32;  // the DDS types bound slot sequences at 32

}  // namespace cdemo::core
