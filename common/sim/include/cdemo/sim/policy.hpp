#pragma once

#include <functional>

#include "cdemo/core/free_space.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/core/selectors.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/sim/simulator.hpp"

// The dribbling behaviour's kick cycle (Fig. 5 of the paper) over the simulator's
// primitives: search ball, approach, line up, scan, decide, kick. The robot agent's
// FSM runs the same steps one by one; the oracle's rollouts run them here.
namespace cdemo::sim {

// World bearing from the ball to the opponent goal centre: where a shot is aimed.
[[nodiscard]] double shot_bearing(const WorldState& world);
// World bearing of the centre of free-space slot `slot` as seen by the attacker now.
[[nodiscard]] double slot_bearing(const WorldState& world, const core::SlotFan& fan, int slot);

// Everything before a decision: search the ball if it is out of sight, approach it,
// line up and scan for free space. False when the trial ended on the way.
bool prepare_decision(Simulator& sim, const std::function<void(const WorldState&)>& on_image = {});

// A shot: the strong kick at the goal centre.
KickReport shoot(Simulator& sim);
// A dribble: the weak kick along the centre bearing of `slot`. Throws
// std::out_of_range for a slot outside the fan.
KickReport dribble(Simulator& sim, const core::SlotFan& fan, int slot);

struct CycleResult {
  core::Action action = core::Action::kShoot;
  int slot = -1;  // dribble slot, -1 for a shot
  KickReport kick;
};

// One decision and its kick from where the robot stands (lined up and scanned),
// with the hand-coded selectors on the ground-truth free space.
CycleResult decide_and_kick(Simulator& sim, const core::HandCodedSelectors& selectors,
                            double ray_step);

// Plays the hand-coded policy until the trial ends or `max_cycles` kick cycles ran.
void play_hand_coded(Simulator& sim, const core::HandCodedSelectors& selectors, double ray_step,
                     int max_cycles = 200);

// True when a strong kick at the goal centre from here would score with the kick's
// nominal (noise-free) distance and direction: "a direct shot is possible".
[[nodiscard]] bool clear_shot(const Simulator& sim);

// Like play_hand_coded, but shoots whenever clear_shot() holds: the hand-coded policy as
// a teacher who already corrects its missed shots would leave it.
void play_hand_coded_taking_clear_shots(Simulator& sim, const core::HandCodedSelectors& selectors,
                                        double ray_step, int max_cycles = 200);

// The policy an HA+CD robot follows: Algorithms 1 and 2 on the ground-truth free
// space, replaced by the most similar correction of `corrections` above tau (the
// decider's reuse rule, foul memory included when its config asks for it). With null
// corrections it is play_hand_coded.
// `memory` carries what the trial so far has taught foul memory (e.g. that the kick
// just evaluated fouled); it is used only when the decider's config asks for it.
void play_corrected(Simulator& sim, const core::CorrectiveDecider& decider,
                    const core::CorrectionLookup* corrections, double ray_step,
                    core::TrialMemory memory = {}, int max_cycles = 200);

// One decision of that policy and its kick; `memory` (may be null) carries foul memory.
CycleResult decide_corrected_and_kick(Simulator& sim, const core::CorrectiveDecider& decider,
                                      const core::CorrectionLookup* corrections,
                                      core::TrialMemory* memory, double ray_step);

}  // namespace cdemo::sim
