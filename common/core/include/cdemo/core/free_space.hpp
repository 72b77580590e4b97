#pragma once

#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"

namespace cdemo::core {

// Geometry of the N-slot free-space fan over the 180 degrees in front of the robot.
class SlotFan {
 public:
  // Throws std::invalid_argument unless 3 <= slot_count <= kMaxSlotCount.
  explicit SlotFan(int slot_count);

  [[nodiscard]] int count() const { return count_; }
  [[nodiscard]] double width() const { return width_; }
  // Bearing of the centre of slot i (radians, 0 straight ahead, positive left).
  [[nodiscard]] double centre(int slot) const;
  [[nodiscard]] double lower_edge(int slot) const;
  // The slot whose sector holds `bearing`, or -1 when it lies behind the robot
  // (bearing_behind). A bearing on an edge, +-pi/2 up to kFanEdgeSlack, is in the
  // edge slot: 0 for -pi/2, N-1 for +pi/2.
  [[nodiscard]] int slot_of(double bearing) const;

 private:
  int count_;
  double width_;
};

// How far past +-pi/2 a bearing still counts as on the edge of the fan. States carry
// bearings as float: pi/2 as a float is 4.4e-8 above pi/2, and a bearing computed in
// float can be a few ulps (1.2e-7 each) further. Without the slack such a goal was in
// front for Algorithms 1 and 2 but had no goal slot in Algorithm 3.
inline constexpr double kFanEdgeSlack = 1e-6;

// The one front/behind test, used by Algorithms 1, 2, 3, goal_slot, SlotFan::slot_of
// and the CorrectionIndex: the paper's goalAngle < -pi/2 or goalAngle > pi/2, with
// the edges widened by kFanEdgeSlack. NaN is behind.
[[nodiscard]] bool bearing_behind(double bearing);
[[nodiscard]] bool goal_behind(float goal_angle);

// Checks a state against the configuration: slot count, finite non-negative
// distances no larger than the maximum range, flags of 0/1, finite goal values.
// The error names the field and the index.
[[nodiscard]] Result<void> validate_state(const ObservedState& state, const DecisionConfig& config);

// Builds a state with every slot clear up to max range, for tests and examples.
[[nodiscard]] ObservedState make_open_state(const DecisionConfig& config, float goal_angle,
                                            float goal_dist);

}  // namespace cdemo::core
