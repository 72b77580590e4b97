#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/core/decision_config.hpp"
#include "cdemo/robot_model/perception_model.hpp"
#include "cdemo/sim/pose_estimator.hpp"
#include "cdemo/sim/rollout.hpp"

namespace cdemo::robot_model {

// The evaluated first choice at a trial's first decision point(s), then the robot's
// corrected policy over `corrections` (null: the hand-coded one). At kAction a dribble's
// direction is the robot's own; at kDribbleDirection the action is a dribble and the
// direction the given slot. With `first_correction_id` the forced choice counts as that
// stored correction for foul memory.
class ForcedFirstChoice final : public behavior::DecisionMaker {
 public:
  ForcedFirstChoice(const core::DecisionConfig& decision, const core::CorrectionLookup* corrections,
                    core::DecisionPoint point, core::Choice first,
                    std::optional<std::uint64_t> first_correction_id = std::nullopt);
  [[nodiscard]] core::Decision decide(const behavior::DecisionContext& context) override;
  void on_foul(std::uint32_t trial) override { corrected_.on_foul(trial); }

 private:
  behavior::CorrectedDecisionMaker corrected_;
  core::DecisionPoint point_;
  core::Choice first_;
  std::optional<std::uint64_t> first_correction_id_;
  bool done_ = false;
};

// How a trial played on the model ended.
struct ModelTrial {
  sim::Outcome outcome = sim::Outcome::kNone;
  double time_s = 0.0;
  int fouls = 0;
};

// A rollout in the robot's own skills: the robot's DribblingFsm (search, approach,
// line-up, scan, kick: estimate-driven, on the simulator's motion) with the perception
// error model in place of the cameras, deciding with the reuse rule over the rollout's
// corrections (foul memory as the config says). It starts at the decision with the
// robot's own observed state, forces the evaluated first choice, and plays on until the
// trial ends. What the oracle teacher confirms its corrections with.
class RobotRolloutPlayer final : public sim::RolloutPlayer {
 public:
  // Throws core::ConfigError for an invalid config or model.
  RobotRolloutPlayer(core::DecisionConfig decision, PerceptionErrorModel model,
                     sim::PoseNoise pose_noise = {});
  void play(sim::Simulator& sim, core::DecisionPoint point, const core::Choice& first,
            const sim::RolloutSetting& setting, std::uint64_t seed) const override;
  [[nodiscard]] std::string name() const override { return "robot FSM, perception model"; }
  // A whole trial from the simulator's current world (the trial's start), the robot's FSM
  // from kSearchBall on the model, deciding with `decisions`.
  [[nodiscard]] ModelTrial play_trial(sim::Simulator& sim, behavior::DecisionMaker& decisions,
                                      std::uint64_t seed) const;

 private:
  // Runs the FSM on the model: resumed at the decision (`resume`, with `observed` if
  // any) or from the trial's start.
  void run_fsm(sim::Simulator& sim, behavior::DecisionMaker& decisions, std::uint64_t seed,
               bool resume, const core::ObservedState* observed) const;

  core::DecisionConfig decision_;
  PerceptionErrorModel model_;
  sim::PoseNoise pose_noise_;
};

}  // namespace cdemo::robot_model
