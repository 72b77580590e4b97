#include "cdemo/behavior/dribbling_fsm.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cdemo/vision/perception.hpp"

namespace cdemo::behavior {

std::string_view to_string(FsmState state) {
  switch (state) {
    case FsmState::kSearchBall:
      return "search_ball";
    case FsmState::kApproachBall:
      return "approach_ball";
    case FsmState::kLineUp:
      return "line_up";
    case FsmState::kScanFreeSpace:
      return "scan_free_space";
    case FsmState::kSelectAction:
      return "select_action";
    case FsmState::kSelectDribbleDirection:
      return "select_dribble_direction";
    case FsmState::kKick:
      return "kick";
    case FsmState::kFinished:
      return "finished";
  }
  return "unknown";
}

FsmState next_state(FsmState current, const StepOutcome& outcome) {
  if (current == FsmState::kFinished || outcome.trial_over) return FsmState::kFinished;
  switch (current) {
    case FsmState::kSearchBall:
      return outcome.ball_found ? FsmState::kApproachBall : FsmState::kSearchBall;
    case FsmState::kApproachBall:
      return outcome.ball_lost ? FsmState::kSearchBall : FsmState::kLineUp;
    case FsmState::kLineUp:
      return outcome.ball_lost ? FsmState::kSearchBall : FsmState::kScanFreeSpace;
    case FsmState::kScanFreeSpace:
      return outcome.ball_lost ? FsmState::kSearchBall : FsmState::kSelectAction;
    case FsmState::kSelectAction:
      return outcome.action == core::Action::kShoot ? FsmState::kKick
                                                    : FsmState::kSelectDribbleDirection;
    case FsmState::kSelectDribbleDirection:
      return FsmState::kKick;
    case FsmState::kKick:
      // The ball has moved: find it again (Fig. 5 loops back through the search).
      return FsmState::kSearchBall;
    case FsmState::kFinished:
      break;
  }
  return FsmState::kFinished;
}

void FsmConfig::validate() const {
  if (max_steps <= 0) throw std::invalid_argument("FsmConfig.max_steps must be positive");
  if ((request_nonce & 0xFFFFFFFFULL) != 0) {
    throw std::invalid_argument("FsmConfig.request_nonce must leave the low 32 bits zero");
  }
  if (first_request == 0) throw std::invalid_argument("FsmConfig.first_request must be positive");
}

DribblingFsm::DribblingFsm(hardware::RobotHardware hardware, DecisionMaker& decisions,
                           FreeSpacePerception& perception, FsmConfig config)
    : hw_(hardware),
      decisions_maker_(decisions),
      perception_(perception),
      config_(config),
      fan_(config.slot_count),
      next_request_(config.first_request) {
  config_.validate();
}

void DribblingFsm::reset(std::uint32_t trial) {
  trial_ = trial;
  state_ = FsmState::kSearchBall;
  state_entered_s_ = hw_.referee.elapsed_s();
  steps_ = 0;
  observation_.reset();
  pose_estimate_.reset();
  decisions_.clear();
}

double DribblingFsm::time_in_state_s() const { return hw_.referee.elapsed_s() - state_entered_s_; }

StepOutcome DribblingFsm::from_skill(const hardware::SkillResult& result) {
  StepOutcome outcome;
  outcome.trial_over = result.trial_over;
  outcome.ball_lost = result.ball_lost;
  return outcome;
}

StepOutcome DribblingFsm::act(FsmState state) {
  switch (state) {
    case FsmState::kSearchBall:
      return search_ball();
    case FsmState::kApproachBall:
      return approach_ball();
    case FsmState::kLineUp:
      return line_up();
    case FsmState::kScanFreeSpace:
      return scan_free_space();
    case FsmState::kSelectAction:
      return select_action();
    case FsmState::kSelectDribbleDirection:
      return select_dribble_direction();
    case FsmState::kKick:
      return kick();
    case FsmState::kFinished:
      break;
  }
  StepOutcome done;
  done.trial_over = true;
  return done;
}

FsmState DribblingFsm::step() {
  if (state_ == FsmState::kFinished) return state_;
  StepOutcome outcome = act(state_);
  if (hw_.referee.trial_over()) outcome.trial_over = true;
  ++steps_;
  if (steps_ >= config_.max_steps) outcome.trial_over = true;
  const FsmState next = next_state(state_, outcome);
  if (next != state_) state_entered_s_ = hw_.referee.elapsed_s();
  state_ = next;
  return state_;
}

void DribblingFsm::run(const StepObserver& observer) {
  while (state_ != FsmState::kFinished) {
    step();
    if (observer) observer(*this);
  }
}

StepOutcome DribblingFsm::search_ball() {
  const auto result = hw_.motion.search_ball();
  StepOutcome outcome = from_skill(result);
  outcome.ball_found = !result.ball_lost;
  return outcome;
}

StepOutcome DribblingFsm::approach_ball() { return from_skill(hw_.motion.approach_ball()); }

StepOutcome DribblingFsm::line_up() { return from_skill(hw_.motion.line_up()); }

StepOutcome DribblingFsm::scan_free_space() {
  perception_.begin();
  const auto result = hw_.head.scan(
      [this](double pan, double tilt) { perception_.add_frame(hw_.camera.capture(), pan, tilt); });
  StepOutcome outcome = from_skill(result);
  if (!outcome.trial_over && !outcome.ball_lost) {
    const auto time_ns = static_cast<std::int64_t>(std::llround(hw_.referee.elapsed_s() * 1e9));
    pose_estimate_ = hw_.localization.estimate_pose();
    observation_ = perception_.finish(*pose_estimate_, config_.robot_id, time_ns);
  }
  return outcome;
}

core::Decision DribblingFsm::decide(core::DecisionPoint point) {
  DecisionContext context;
  context.point = point;
  context.state = *observation_;
  context.robot_id = config_.robot_id;
  context.request_id = config_.request_nonce | next_request_++;
  context.trial = trial_;
  context.sim_time_s = hw_.referee.elapsed_s();
  if (point == core::DecisionPoint::kDribbleDirection) {
    // The paper's robot offers every slot of the fan.
    for (int i = 0; i < fan_.count(); ++i) context.offered_slots.push_back(i);
  }
  auto decision = decisions_maker_.decide(context);
  decisions_.push_back({context.request_id, context.sim_time_s, context.state, decision});
  return decision;
}

StepOutcome DribblingFsm::select_action() {
  StepOutcome outcome;
  if (!observation_) {
    outcome.ball_lost = true;  // cannot happen via next_state; be safe
    return outcome;
  }
  chosen_action_ = decide(core::DecisionPoint::kAction).final_choice.action;
  chosen_slot_ = -1;
  outcome.action = chosen_action_;
  return outcome;
}

StepOutcome DribblingFsm::select_dribble_direction() {
  const auto decision = decide(core::DecisionPoint::kDribbleDirection);
  chosen_action_ = core::Action::kDribble;
  chosen_slot_ = decision.final_choice.slot;
  return {};
}

StepOutcome DribblingFsm::kick() {
  double bearing = 0.0;
  hardware::KickKind kind = hardware::KickKind::kStrong;
  if (chosen_action_ == core::Action::kShoot) {
    // Aim at the goal centre as the robot believes it to be.
    bearing = observation_ ? observation_->goal_angle : 0.0;
  } else {
    kind = hardware::KickKind::kWeak;
    bearing = fan_.centre(chosen_slot_);
  }
  const auto result = hw_.motion.kick(kind, bearing);
  if (result.foul) decisions_maker_.on_foul(trial_);
  return from_skill(result);
}

}  // namespace cdemo::behavior
