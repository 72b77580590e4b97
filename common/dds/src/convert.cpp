#include "cdemo/dds/convert.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>

#include "cdemo/core/free_space.hpp"

namespace cdemo::dds {

msg::DecisionPoint to_msg(core::DecisionPoint point) {
  return point == core::DecisionPoint::kAction ? msg::DECISION_ACTION
                                               : msg::DECISION_DRIBBLE_DIRECTION;
}

Result<core::DecisionPoint> from_msg(msg::DecisionPoint point) {
  switch (point) {
    case msg::DECISION_ACTION:
      return core::DecisionPoint::kAction;
    case msg::DECISION_DRIBBLE_DIRECTION:
      return core::DecisionPoint::kDribbleDirection;
  }
  return Error{"unknown decision point " + std::to_string(static_cast<int>(point))};
}

msg::CorrectionKind to_msg(core::CorrectionKind kind) {
  return kind == core::CorrectionKind::kApproval ? msg::KIND_APPROVAL : msg::KIND_CORRECTION;
}

Result<core::CorrectionKind> from_msg(msg::CorrectionKind kind) {
  switch (kind) {
    case msg::KIND_CORRECTION:
      return core::CorrectionKind::kCorrection;
    case msg::KIND_APPROVAL:
      return core::CorrectionKind::kApproval;
  }
  return Error{"unknown kind " + std::to_string(static_cast<int>(kind))};
}

msg::TrialOutcome to_msg(core::Outcome outcome) {
  switch (outcome) {
    case core::Outcome::kGoal:
      return msg::OUTCOME_GOAL;
    case core::Outcome::kOut:
      return msg::OUTCOME_OUT;
    case core::Outcome::kOwnGoal:
      return msg::OUTCOME_OWN_GOAL;
    case core::Outcome::kMissed:
      return msg::OUTCOME_MISSED;
    case core::Outcome::kTimeout:
    case core::Outcome::kNone:
      break;
  }
  return msg::OUTCOME_TIMEOUT;
}

Result<core::Outcome> from_msg(msg::TrialOutcome outcome) {
  switch (outcome) {
    case msg::OUTCOME_GOAL:
      return core::Outcome::kGoal;
    case msg::OUTCOME_OUT:
      return core::Outcome::kOut;
    case msg::OUTCOME_OWN_GOAL:
      return core::Outcome::kOwnGoal;
    case msg::OUTCOME_MISSED:
      return core::Outcome::kMissed;
    case msg::OUTCOME_TIMEOUT:
      return core::Outcome::kTimeout;
  }
  return Error{"unknown outcome " + std::to_string(static_cast<int>(outcome))};
}

msg::Action to_msg(core::Action action) {
  return action == core::Action::kShoot ? msg::ACTION_SHOOT : msg::ACTION_DRIBBLE;
}

Result<core::Action> from_msg(msg::Action action) {
  if (action == msg::ACTION_SHOOT) return core::Action::kShoot;
  if (action == msg::ACTION_DRIBBLE) return core::Action::kDribble;
  return Error{"unknown action " + std::to_string(static_cast<int>(action))};
}

msg::DecisionChoice to_msg(const core::Choice& choice) {
  msg::DecisionChoice out;
  out.action(to_msg(choice.action));
  out.slot(static_cast<int16_t>(choice.slot));
  return out;
}

Result<core::Choice> from_msg(const msg::DecisionChoice& choice, core::DecisionPoint point,
                              const core::DecisionConfig& config) {
  core::Choice out;
  auto action = from_msg(choice.action());
  if (!action) return action.error();
  out.action = action.value();
  if (point == core::DecisionPoint::kDribbleDirection) {
    if (choice.slot() < 0 || choice.slot() >= config.slot_count) {
      return Error{"slot " + std::to_string(choice.slot()) + " is outside [0, " +
                   std::to_string(config.slot_count - 1) + "]"};
    }
    out.action = core::Action::kDribble;
    out.slot = choice.slot();
  } else {
    out.slot = -1;
  }
  return out;
}

msg::ObservedState to_msg(const core::ObservedState& state) {
  msg::ObservedState out;
  out.robot_id(state.robot_id);
  out.time_ns(static_cast<uint64_t>(state.time_ns));
  out.slot_dist(state.slot_dist);
  std::vector<bool> flags(state.goal_flags.begin(), state.goal_flags.end());
  out.goal_flags(flags);
  out.goal_angle(state.goal_angle);
  out.goal_dist(state.goal_dist);
  return out;
}

namespace {

// The 64-bit fields the store keeps in SQLite's signed integers: 2^63 and more would be
// stored negative, so they are refused where a sample is converted.
constexpr std::uint64_t kMaxStoredInteger = static_cast<std::uint64_t>(INT64_MAX);

Result<void> check_stored_integer(const char* field, std::uint64_t value) {
  if (value <= kMaxStoredInteger) return ok_result();
  return Error{std::string(field) + " must be in [0, " + std::to_string(kMaxStoredInteger) +
               "], got " + std::to_string(value)};
}

}  // namespace

Result<core::ObservedState> from_msg(const msg::ObservedState& state,
                                     const core::DecisionConfig& config) {
  if (auto time = check_stored_integer("time_ns", state.time_ns()); !time) return time.error();
  core::ObservedState out;
  out.robot_id = state.robot_id();
  out.time_ns = static_cast<std::int64_t>(state.time_ns());
  out.slot_dist = state.slot_dist();
  out.goal_flags.assign(state.goal_flags().begin(), state.goal_flags().end());
  out.goal_angle = state.goal_angle();
  out.goal_dist = state.goal_dist();
  if (auto valid = core::validate_state(out, config); !valid) return valid.error();
  return out;
}

msg::Correction to_msg(const core::Correction& c) {
  msg::Correction out;
  out.correction_id(c.id);
  out.point(to_msg(c.point));
  out.state(to_msg(c.state));
  out.choice(to_msg(c.choice));
  out.author_robot(c.author_robot);
  out.teacher_id(c.teacher);
  out.created_ns(static_cast<uint64_t>(c.created_ns));
  out.revision(c.revision);
  out.version(c.version);
  out.status(c.live ? msg::CORRECTION_LIVE : msg::CORRECTION_RETRACTED);
  out.kind(to_msg(c.kind));
  return out;
}

Result<core::Correction> from_msg(const msg::Correction& c, const core::DecisionConfig& config) {
  core::Correction out;
  out.id = c.correction_id();
  const std::string where = "correction " + std::to_string(out.id) + ": ";
  for (const auto& [field, value] :
       {std::pair{"correction_id", c.correction_id()}, std::pair{"created_ns", c.created_ns()},
        std::pair{"revision", c.revision()}}) {
    if (auto in_range = check_stored_integer(field, value); !in_range) {
      return Error{where + in_range.error().message};
    }
  }
  auto point = from_msg(c.point());
  if (!point) return Error{where + point.error().message};
  out.point = point.value();
  auto state = from_msg(c.state(), config);
  if (!state) return Error{where + "state." + state.error().message};
  out.state = std::move(state).value();
  auto choice = from_msg(c.choice(), out.point, config);
  if (!choice) return Error{where + choice.error().message};
  out.choice = choice.value();
  if (c.teacher_id().size() > kMaxTeacherIdLength) {
    return Error{where + "teacher_id longer than " + std::to_string(kMaxTeacherIdLength)};
  }
  out.author_robot = c.author_robot();
  out.teacher = c.teacher_id();
  out.created_ns = static_cast<std::int64_t>(c.created_ns());
  out.revision = c.revision();
  out.version = c.version();
  if (c.status() != msg::CORRECTION_LIVE && c.status() != msg::CORRECTION_RETRACTED) {
    return Error{where + "unknown status"};
  }
  out.live = c.status() == msg::CORRECTION_LIVE;
  auto kind = from_msg(c.kind());
  if (!kind) return Error{where + kind.error().message};
  out.kind = kind.value();
  return out;
}

std::uint64_t wall_clock_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace cdemo::dds
