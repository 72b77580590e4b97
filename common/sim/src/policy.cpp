#include "cdemo/sim/policy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cdemo/sim/ground_truth.hpp"

namespace cdemo::sim {

double shot_bearing(const WorldState& world) {
  const Vec2 d = world.field.opponent_goal_centre() - world.ball;
  return std::atan2(d.y(), d.x());
}

double slot_bearing(const WorldState& world, const core::SlotFan& fan, int slot) {
  if (slot < 0 || slot >= fan.count()) {
    throw std::out_of_range("dribble slot " + std::to_string(slot) + " is outside the fan of " +
                            std::to_string(fan.count()) + " slots");
  }
  return normalize_angle(world.attacker.heading + fan.centre(slot));
}

bool prepare_decision(Simulator& sim, const std::function<void(const WorldState&)>& on_image) {
  (void)sim.search_ball();
  (void)sim.approach_ball();
  (void)sim.line_up();
  (void)sim.scan_free_space(on_image);
  return !sim.finished();
}

KickReport shoot(Simulator& sim) {
  return sim.kick(KickStrength::kStrong, shot_bearing(sim.world()));
}

KickReport dribble(Simulator& sim, const core::SlotFan& fan, int slot) {
  return sim.kick(KickStrength::kWeak, slot_bearing(sim.world(), fan, slot));
}

CycleResult decide_and_kick(Simulator& sim, const core::HandCodedSelectors& selectors,
                            double ray_step) {
  CycleResult result;
  const WorldState& world = sim.world();
  const core::ObservedState state =
      observe_truth(world, selectors.config(), world.attacker, ray_step);
  result.action = selectors.select_action(state);
  if (result.action == core::Action::kShoot) {
    result.kick = shoot(sim);
  } else {
    result.slot = selectors.select_dribble_slot(state);
    result.kick = dribble(sim, selectors.fan(), result.slot);
  }
  return result;
}

void play_hand_coded(Simulator& sim, const core::HandCodedSelectors& selectors, double ray_step,
                     int max_cycles) {
  for (int cycle = 0; cycle < max_cycles && !sim.finished(); ++cycle) {
    if (!prepare_decision(sim)) break;
    (void)decide_and_kick(sim, selectors, ray_step);
  }
}

bool clear_shot(const Simulator& sim) {
  if (sim.finished()) return false;
  SimConfig nominal = sim.config();
  nominal.noiseless = true;
  nominal.record_trajectory = false;
  Simulator probe(sim.world(), nominal, 0, sim.time_limit_s());
  (void)shoot(probe);
  return probe.outcome() == Outcome::kGoal && probe.fouls() == 0;
}

void play_hand_coded_taking_clear_shots(Simulator& sim, const core::HandCodedSelectors& selectors,
                                        double ray_step, int max_cycles) {
  for (int cycle = 0; cycle < max_cycles && !sim.finished(); ++cycle) {
    if (!prepare_decision(sim)) break;
    if (clear_shot(sim)) {
      (void)shoot(sim);
    } else {
      (void)decide_and_kick(sim, selectors, ray_step);
    }
  }
}

CycleResult decide_corrected_and_kick(Simulator& sim, const core::CorrectiveDecider& decider,
                                      const core::CorrectionLookup* corrections,
                                      core::TrialMemory* memory, double ray_step) {
  CycleResult result;
  const WorldState& world = sim.world();
  const core::ObservedState state =
      observe_truth(world, decider.config(), world.attacker, ray_step);
  const auto* withheld = memory != nullptr ? &memory->withheld() : nullptr;
  const core::Decision action =
      decider.decide(core::DecisionPoint::kAction, state, corrections, withheld);
  if (memory != nullptr) memory->note(action);
  result.action = action.final_choice.action;
  const int fouls_before = sim.fouls();
  if (result.action == core::Action::kShoot) {
    result.kick = shoot(sim);
  } else {
    const core::Decision direction =
        decider.decide(core::DecisionPoint::kDribbleDirection, state, corrections, withheld);
    if (memory != nullptr) memory->note(direction);
    result.slot = direction.final_choice.slot;
    result.kick = dribble(sim, decider.selectors().fan(), result.slot);
  }
  if (memory != nullptr && sim.fouls() > fouls_before) memory->on_foul();
  return result;
}

void play_corrected(Simulator& sim, const core::CorrectiveDecider& decider,
                    const core::CorrectionLookup* corrections, double ray_step,
                    core::TrialMemory memory, int max_cycles) {
  core::TrialMemory* remember = decider.config().reuse.foul_memory ? &memory : nullptr;
  for (int cycle = 0; cycle < max_cycles && !sim.finished(); ++cycle) {
    if (!prepare_decision(sim)) break;
    (void)decide_corrected_and_kick(sim, decider, corrections, remember, ray_step);
  }
}

}  // namespace cdemo::sim
