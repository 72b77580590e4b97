#include "cdemo/robot_model/robot_rollout.hpp"

#include <memory>
#include <optional>

#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/behavior/dribbling_fsm.hpp"
#include "cdemo/sim_backend/simulated_robot.hpp"

namespace cdemo::robot_model {
namespace {

// Independent streams for the pose estimate and the two percept sources.
constexpr std::uint64_t kPoseStream = 0x9E3779B97F4A7C15ULL;
constexpr std::uint64_t kFreeSpaceStream = 0xC2B2AE3D27D4EB4FULL;
constexpr std::uint64_t kBallStream = 0x165667B19E3779F9ULL;

}  // namespace

ForcedFirstChoice::ForcedFirstChoice(const core::DecisionConfig& decision,
                                     const core::CorrectionLookup* corrections,
                                     core::DecisionPoint point, core::Choice first,
                                     std::optional<std::uint64_t> first_correction_id)
    // Not owned: the lookup outlives the trial it is played in.
    : corrected_(decision, std::shared_ptr<const core::CorrectionLookup>(
                               std::shared_ptr<const void>(), corrections)),
      point_(point),
      first_(first),
      first_correction_id_(first_correction_id) {}

core::Decision ForcedFirstChoice::decide(const behavior::DecisionContext& context) {
  if (done_) return corrected_.decide(context);
  core::Decision forced;
  forced.point = context.point;
  forced.source = core::DecisionSource::kTeacher;
  if (context.point == core::DecisionPoint::kAction) {
    const bool evaluated_here = point_ == core::DecisionPoint::kAction;
    forced.final_choice = evaluated_here ? first_ : core::Choice{core::Action::kDribble, -1};
    // A shot ends the forcing; so does a dribble evaluated here (its direction is the
    // robot's own).
    done_ = forced.final_choice.action == core::Action::kShoot || evaluated_here;
  } else {
    forced.final_choice = first_;
    done_ = true;
  }
  forced.hand_coded = forced.final_choice;
  if (first_correction_id_ && context.point == point_) {
    // The evaluated choice is a stored correction: foul memory may withhold it.
    forced.source = core::DecisionSource::kCorrection;
    forced.best_match = core::Match{*first_correction_id_, 1.0, forced.final_choice, -1};
    corrected_.note(forced);
  }
  return forced;
}

RobotRolloutPlayer::RobotRolloutPlayer(core::DecisionConfig decision, PerceptionErrorModel model,
                                       sim::PoseNoise pose_noise)
    : decision_(std::move(decision)), model_(std::move(model)), pose_noise_(pose_noise) {
  decision_.validate();
  model_.validate();
  pose_noise_.validate();
}

void RobotRolloutPlayer::run_fsm(sim::Simulator& sim, behavior::DecisionMaker& decisions,
                                 std::uint64_t seed, bool resume,
                                 const core::ObservedState* observed) const {
  sim::PoseEstimator estimator(pose_noise_, seed ^ kPoseStream);
  sim_backend::SimulatedRobot robot(sim, estimator);
  behavior::FreeSpacePerception free_space(
      std::make_unique<ModelledFreeSpace>(sim, decision_, model_, seed ^ kFreeSpaceStream),
      decision_);
  behavior::BallPerception ball(
      std::make_unique<ModelledBallPercepts>(sim, model_, seed ^ kBallStream));
  behavior::FsmConfig fsm_config;
  fsm_config.slot_count = decision_.slot_count;
  behavior::DribblingFsm fsm(robot.hardware(), decisions, free_space, ball, fsm_config);
  if (resume) {
    std::optional<core::ObservedState> state;
    if (observed != nullptr) state = *observed;
    fsm.resume_at_decision(0, state);
  } else {
    fsm.reset(0);
  }
  fsm.run();
}

void RobotRolloutPlayer::play(sim::Simulator& sim, core::DecisionPoint point,
                              const core::Choice& first, const sim::RolloutSetting& setting,
                              std::uint64_t seed) const {
  ForcedFirstChoice decisions(decision_, setting.corrections, point, first,
                              setting.first_correction_id);
  run_fsm(sim, decisions, seed, true, setting.observed);
}

ModelTrial RobotRolloutPlayer::play_trial(sim::Simulator& sim, behavior::DecisionMaker& decisions,
                                          std::uint64_t seed) const {
  run_fsm(sim, decisions, seed, false, nullptr);
  return {sim.outcome(), sim.world().time_s, sim.fouls()};
}

}  // namespace cdemo::robot_model
