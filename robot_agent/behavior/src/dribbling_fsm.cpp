#include "cdemo/behavior/dribbling_fsm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/vision/camera.hpp"

namespace cdemo::behavior {
namespace {

// "0.35", "-1.20": trace text for people.
std::string fixed(double value, int decimals) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

}  // namespace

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
  search.validate();
  finite_in(look_tilt, vision::kHeadPitchMin, vision::kHeadPitchMax, "look_tilt");
  finite_in(approach_distance_m, 0.1, 1.0, "approach_distance_m");
  finite_in(skip_walk_m, 0.0, 0.5, "skip_walk_m");
  finite_in(skip_turn_rad, 0.0, 1.0, "skip_turn_rad");
  finite_in(line_up_reach_m, 0.0, 1.0, "line_up_reach_m");
  finite_in(expected_shot_m, 0.0, 20.0, "expected_shot_m");
  finite_in(expected_dribble_m, 0.0, 20.0, "expected_dribble_m");
  if (line_up_retries < 0 || line_up_retries > 100) {
    throw std::invalid_argument("BallSkillsConfig.line_up_retries must be in [0, 100]");
  }
}

void FsmConfig::validate() const {
  ball.validate();
  stuck.validate();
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
      next_request_(config.first_request),
      search_(config.ball.search),
      stuck_(config.stuck) {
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
  search_.reset();
  stuck_.reset();
  trace_ = {};
  approach_fouls_ = 0;
}

void DribblingFsm::resume_at_decision(std::uint32_t trial,
                                      const std::optional<core::ObservedState>& observed) {
  reset(trial);
  observation_ = observed;
  state_ = observed ? FsmState::kSelectAction : FsmState::kScanFreeSpace;
}

double DribblingFsm::time_in_state_s() const { return hw_.referee.elapsed_s() - state_entered_s_; }

StepOutcome DribblingFsm::track(const hardware::SkillResult& result) {
  ball_.moved(result.odometry);
  search_.moved(result.odometry);
  if (result.foul) trace_.foul = true;
  if (result.ball_lost) {
    // After a foul the referee put the ball back where the robot did not see it go: the
    // old belief says nothing about where it is now.
    if (result.foul) {
      ball_.reset();
    } else {
      forget_ball();
    }
  }
  StepOutcome outcome;
  outcome.trial_over = result.trial_over;
  outcome.ball_lost = result.ball_lost;
  if (result.ball_lost) outcome.why = result.foul ? "foul: the ball was put back" : "ball lost";
  return outcome;
}

void DribblingFsm::forget_ball() {
  if (const auto& estimate = ball_.estimate()) search_.set_hint(estimate->position);
  ball_.reset();
}

bool DribblingFsm::look_for_ball(double pan, double tilt) {
  ball_.forget_percept();
  head_pan_ = pan;
  head_tilt_ = tilt;
  bool fused_any = false;
  for (auto camera : {hardware::CameraId::kBottom, hardware::CameraId::kTop}) {
    const bool fused = ball_.add_frame(hw_.camera.capture(camera), camera, pan, tilt);
    fused_any = fused || fused_any;
    BallSighting sighting;
    sighting.camera = camera;
    sighting.pan = pan;
    sighting.tilt = tilt;
    sighting.fused = fused;
    if (const auto& percept = ball_.camera_percept()) {
      sighting.seen = true;
      sighting.clipped = percept->clipped;
      sighting.distance = percept->distance;
      sighting.bearing = percept->bearing;
    }
    trace_.sightings.push_back(sighting);
  }
  return fused_any;
}

void DribblingFsm::begin_trace() {
  trace_ = {};
  trace_.trial = trial_;
  trace_.step = steps_;
  trace_.start_s = hw_.referee.elapsed_s();
  trace_.state = std::string(to_string(state_));
}

void DribblingFsm::end_trace(const StepOutcome& outcome, FsmState next) {
  trace_.end_s = hw_.referee.elapsed_s();
  trace_.next_state = std::string(to_string(next));
  trace_.transition = outcome.why;
  if (trace_.transition.empty()) {
    if (outcome.trial_over) {
      trace_.transition = "trial over";
    } else if (next == state_) {
      trace_.transition = "again";
    } else {
      trace_.transition = "done";
    }
  }
  trace_.head_pan = head_pan_;
  trace_.head_tilt = head_tilt_;
  trace_.ball = ball_.estimate();
  trace_.search_hint = search_.hint();
  stuck_.observe(trace_);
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
  begin_trace();
  StepOutcome outcome = act(state_);
  if (hw_.referee.trial_over()) outcome.trial_over = true;
  ++steps_;
  if (steps_ >= config_.max_steps) {
    outcome.trial_over = true;
    outcome.why = "step limit";
  }
  const FsmState next = next_state(state_, outcome);
  end_trace(outcome, next);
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

bool DribblingFsm::sweep_for_ball(const SearchSweep& sweep, StepOutcome& outcome) {
  for (double pan : sweep.pans) {
    for (double tilt : sweep.tilts) {
      outcome = track(hw_.head.look(pan, tilt));
      if (outcome.trial_over) return false;
      if (look_for_ball(pan, tilt)) return true;
    }
  }
  return false;
}

StepOutcome DribblingFsm::search_move(const SearchMove& move) {
  trace_.action = move.description;
  switch (move.kind) {
    case SearchMove::Kind::kTurn:
      return track(hw_.motion.turn(move.turn_rad));
    case SearchMove::Kind::kWalk:
      return track(hw_.motion.walk_to(move.walk_to));
    case SearchMove::Kind::kNone:
      break;
  }
  return {};
}

StepOutcome DribblingFsm::search_ball() {
  const SearchSweep sweep = search_.next_sweep();
  trace_.search_rung = std::string(search_.rung());
  trace_.action =
      "sweep " + std::to_string(sweep.pans.size()) + " pans from " + fixed(sweep.pans.front(), 2);
  StepOutcome outcome;
  if (sweep_for_ball(sweep, outcome)) {
    search_.found();
    outcome.ball_found = true;
    outcome.why = "ball found";
    return outcome;
  }
  if (outcome.trial_over) return outcome;
  // Not in sight from here: climb the search ladder (another tilt, a turn, another spot).
  const SearchMove move = search_.after_miss(hw_.localization.estimate_pose());
  outcome = search_move(move);
  outcome.ball_found = false;
  if (outcome.why.empty()) outcome.why = "not seen: " + move.description;
  return outcome;
}

StepOutcome DribblingFsm::approach_ball() {
  const auto& estimate = ball_.estimate();
  if (!estimate) {
    StepOutcome lost;
    lost.ball_lost = true;
    lost.why = "no ball belief";
    return lost;
  }
  const BallSkillsConfig& c = config_.ball;
  const geometry::Vec2 ball = estimate->position;
  const double distance = ball.norm();
  const double bearing = estimate->bearing();
  // The side the robot comes from: straight from where it stands, unless walking up to
  // the ball fouled since the last kick (the spot behind it touches a defender); then a
  // sixty degrees further round the ball each time, alternating sides.
  const double side = approach_side(approach_fouls_);
  if (side == 0.0 && std::abs(distance - c.approach_distance_m) <= c.skip_walk_m &&
      std::abs(bearing) <= c.skip_turn_rad) {
    return {};  // already there
  }
  const double from = bearing + side;  // direction from the spot to the ball
  const geometry::Vec2 spot = ball - c.approach_distance_m * geometry::unit_vector(from);
  const geometry::Vec2 to_ball = ball - spot;
  const double facing = std::atan2(to_ball.y(), to_ball.x());
  trace_.action =
      "walk to (" + fixed(spot.x(), 3) + ", " + fixed(spot.y(), 3) + ", " + fixed(facing, 3) + ")";
  if (side != 0.0) trace_.action += ", coming round by " + fixed(side, 2) + " rad";
  auto outcome = track(hw_.motion.walk_to(geometry::Pose2{spot.x(), spot.y(), facing}));
  if (trace_.foul) ++approach_fouls_;
  return outcome;
}

double DribblingFsm::approach_side(int fouls) {
  // 0, +60, -60, +120, -120 degrees, then round again.
  constexpr double kStep = std::numbers::pi / 3.0;
  switch (fouls % 5) {
    case 1:
      return kStep;
    case 2:
      return -kStep;
    case 3:
      return 2.0 * kStep;
    case 4:
      return -2.0 * kStep;
    default:
      return 0.0;
  }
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
    forget_ball();
    outcome.ball_lost = true;
    outcome.why = "ball not seen before the line-up";
    return outcome;
  }
  const geometry::Vec2 ball = ball_.estimate()->position;
  const double off = (ball - geometry::Vec2(c.approach_distance_m, 0.0)).norm();
  // The approach missed its spot: walk again, but not for ever; after line_up_retries
  // the fine steps close a gap of up to twice the reach.
  const bool retried_enough = stuck_.failed_line_ups() >= c.line_up_retries;
  const double reach = retried_enough ? 2.0 * c.line_up_reach_m : c.line_up_reach_m;
  if (off > reach) {
    outcome.ball_far = true;
    outcome.why = "ball " + fixed(off, 3) + " m from the line-up spot";
    return outcome;
  }
  trace_.action = "line up on (" + fixed(ball.x(), 3) + ", " + fixed(ball.y(), 3) + ")";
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
    trace_.pose_estimate = pose_estimate_;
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
  trace_.decided = true;
  trace_.decision_point = std::string(core::to_string(point));
  trace_.choice = point == core::DecisionPoint::kAction
                      ? std::string(core::to_string(decision.final_choice.action))
                      : "slot " + std::to_string(decision.final_choice.slot);
  trace_.decision_source = std::string(core::to_string(decision.source));
  trace_.decision_reason = decision.reason;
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
  trace_.kicked = true;
  approach_fouls_ = 0;
  trace_.kick = std::string(kind == hardware::KickKind::kStrong ? "strong " : "weak ") +
                fixed(bearing, 3) + " rad";
  if (result.foul) decisions_maker_.on_foul(trial_);
  // Whatever the kick did, the ball is not where it was: find it again, first where the
  // kick should have sent it (unless the referee put it back after a foul).
  ball_.reset();
  if (!result.foul) {
    const double roll = kind == hardware::KickKind::kStrong ? config_.ball.expected_shot_m
                                                            : config_.ball.expected_dribble_m;
    search_.set_hint(ball + roll * geometry::unit_vector(bearing));
  }
  StepOutcome outcome = track(result);
  outcome.ball_lost = true;
  outcome.why = result.foul ? "foul: the ball was put back" : "kicked: find the ball again";
  return outcome;
}

}  // namespace cdemo::behavior
