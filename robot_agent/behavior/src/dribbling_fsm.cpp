#include "cdemo/behavior/dribbling_fsm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cdemo/vision/camera.hpp"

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
      if (outcome.ball_lost) return FsmState::kSearchBall;
      return outcome.ball_far ? FsmState::kApproachBall : FsmState::kScanFreeSpace;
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

void BallSkillsConfig::validate() const {
  auto finite_in = [](double value, double lo, double hi, const char* field) {
    if (!std::isfinite(value) || value < lo || value > hi) {
      throw std::invalid_argument(std::string("BallSkillsConfig.") + field + " must be in [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                  std::to_string(value));
    }
  };
  if (search_pans.empty()) {
    throw std::invalid_argument("BallSkillsConfig.search_pans must not be empty");
  }
  for (double pan : search_pans)
    finite_in(pan, -vision::kHeadYawLimit, vision::kHeadYawLimit, "search_pans");
  finite_in(search_tilt, vision::kHeadPitchMin, vision::kHeadPitchMax, "search_tilt");
  finite_in(look_tilt, vision::kHeadPitchMin, vision::kHeadPitchMax, "look_tilt");
  finite_in(search_turn, -6.3, 6.3, "search_turn");
  finite_in(approach_distance_m, 0.1, 1.0, "approach_distance_m");
  finite_in(skip_walk_m, 0.0, 0.5, "skip_walk_m");
  finite_in(skip_turn_rad, 0.0, 1.0, "skip_turn_rad");
  finite_in(line_up_reach_m, 0.0, 1.0, "line_up_reach_m");
}

void FsmConfig::validate() const {
  ball.validate();
  if (max_steps <= 0) throw std::invalid_argument("FsmConfig.max_steps must be positive");
  if ((request_nonce & 0xFFFFFFFFULL) != 0) {
    throw std::invalid_argument("FsmConfig.request_nonce must leave the low 32 bits zero");
  }
  if (first_request == 0) throw std::invalid_argument("FsmConfig.first_request must be positive");
}

DribblingFsm::DribblingFsm(hardware::RobotHardware hardware, DecisionMaker& decisions,
                           FreeSpacePerception& perception, BallPerception& ball, FsmConfig config)
    : hw_(hardware),
      decisions_maker_(decisions),
      perception_(perception),
      ball_(ball),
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
  ball_.reset();
  decisions_.clear();
}

double DribblingFsm::time_in_state_s() const { return hw_.referee.elapsed_s() - state_entered_s_; }

StepOutcome DribblingFsm::track(const hardware::SkillResult& result) {
  ball_.moved(result.odometry);
  if (result.ball_lost) ball_.reset();
  StepOutcome outcome;
  outcome.trial_over = result.trial_over;
  outcome.ball_lost = result.ball_lost;
  return outcome;
}

bool DribblingFsm::look_for_ball(double pan, double tilt) {
  ball_.forget_percept();
  bool seen = false;
  for (auto camera : {hardware::CameraId::kBottom, hardware::CameraId::kTop}) {
    seen = ball_.add_frame(hw_.camera.capture(camera), camera, pan, tilt) || seen;
  }
  return seen;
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
  const BallSkillsConfig& c = config_.ball;
  StepOutcome outcome;
  for (double pan : c.search_pans) {
    outcome = track(hw_.head.look(pan, c.search_tilt));
    if (outcome.trial_over) return outcome;
    if (look_for_ball(pan, c.search_tilt)) {
      outcome.ball_found = true;
      return outcome;
    }
  }
  // Not in sight from here: turn in place, and the next search looks again.
  outcome = track(hw_.motion.turn(c.search_turn));
  outcome.ball_found = false;
  return outcome;
}

StepOutcome DribblingFsm::approach_ball() {
  const auto& estimate = ball_.estimate();
  if (!estimate) {
    StepOutcome lost;
    lost.ball_lost = true;
    return lost;
  }
  const BallSkillsConfig& c = config_.ball;
  const geometry::Vec2 ball = estimate->position;
  const double distance = ball.norm();
  const double bearing = estimate->bearing();
  if (std::abs(distance - c.approach_distance_m) <= c.skip_walk_m &&
      std::abs(bearing) <= c.skip_turn_rad) {
    return {};  // already there
  }
  // Behind the ball on the line from the robot to it, facing it.
  const geometry::Vec2 spot = ball - c.approach_distance_m * geometry::unit_vector(bearing);
  return track(hw_.motion.walk_to(geometry::Pose2{spot.x(), spot.y(), bearing}));
}

StepOutcome DribblingFsm::line_up() {
  const BallSkillsConfig& c = config_.ball;
  const auto& before = ball_.estimate();
  const double pan =
      before ? std::clamp(before->bearing(), -vision::kHeadYawLimit, vision::kHeadYawLimit) : 0.0;
  StepOutcome outcome = track(hw_.head.look(pan, c.look_tilt));
  if (outcome.trial_over) return outcome;
  // A fresh look at the ball before the fine steps. Seen elsewhere than believed (the
  // walk went astray): the belief starts there. Not seen: search again.
  const bool fused = look_for_ball(pan, c.look_tilt);
  if (!fused && !ball_.restart_at_last_percept()) {
    ball_.reset();
    outcome.ball_lost = true;
    return outcome;
  }
  const geometry::Vec2 ball = ball_.estimate()->position;
  if ((ball - geometry::Vec2(c.approach_distance_m, 0.0)).norm() > c.line_up_reach_m) {
    outcome.ball_far = true;
    return outcome;
  }
  return track(hw_.motion.line_up(ball));
}

StepOutcome DribblingFsm::scan_free_space() {
  perception_.begin();
  const auto result = hw_.head.scan([this](double pan, double tilt) {
    perception_.add_frame(hw_.camera.capture(hardware::CameraId::kTop), pan, tilt);
  });
  StepOutcome outcome = track(result);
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
  const geometry::Vec2 ball = ball_.estimate()
                                  ? ball_.estimate()->position
                                  : geometry::Vec2(config_.ball.approach_distance_m, 0.0);
  const auto result = hw_.motion.kick(kind, bearing, ball);
  if (result.foul) decisions_maker_.on_foul(trial_);
  StepOutcome outcome = track(result);
  // Whatever the kick did, the ball is not where it was: find it again.
  ball_.reset();
  return outcome;
}

}  // namespace cdemo::behavior
