#include "cdemo/station_link/views_from_msg.hpp"

#include <algorithm>
#include <cmath>

#include "cdemo/dds/convert.hpp"

namespace cdemo::station_link {

Result<station::RequestView> request_from_msg(const msg::DecisionRequest& request,
                                              const core::DecisionConfig& config) {
  const std::string where = "decision request R" + std::to_string(request.robot_id()) + " #" +
                            std::to_string(request.request_id()) + ": ";
  station::RequestView out;
  out.robot_id = request.robot_id();
  out.request_id = request.request_id();
  out.incarnation = request.incarnation();
  if (out.robot_id == 0) return Error{where + "robot_id 0"};
  auto point = dds::from_msg(request.point());
  if (!point) return Error{where + "point: " + point.error().message};
  out.point = point.value();
  auto state = dds::from_msg(request.state(), config);
  if (!state) return Error{where + "state." + state.error().message};
  out.state = std::move(state).value();
  auto proposal = dds::from_msg(request.proposal(), out.point, config);
  if (!proposal) return Error{where + "proposal: " + proposal.error().message};
  out.proposal = proposal.value();
  if (request.has_match()) {
    auto choice = dds::from_msg(request.match_choice(), out.point, config);
    if (!choice) return Error{where + "match_choice: " + choice.error().message};
    const double similarity = request.match_similarity();
    if (!std::isfinite(similarity) || similarity < 0.0 || similarity > 1.0) {
      return Error{where + "match_similarity outside [0, 1]"};
    }
    out.match = core::Match{request.match_correction_id(), similarity, choice.value(), -1};
  }
  out.deadline_ns = request.deadline_ns();
  out.mode = request.mode().to_string();
  if (request.offered_slots().size() > dds::kMaxOfferedSlots) {
    return Error{where + std::to_string(request.offered_slots().size()) +
                 " offered slots, more than the bound " + std::to_string(dds::kMaxOfferedSlots)};
  }
  for (auto slot : request.offered_slots()) {
    if (slot < 0 || slot >= config.slot_count) {
      return Error{where + "offered slot " + std::to_string(slot) + " outside [0, " +
                   std::to_string(config.slot_count - 1) + "]"};
    }
    out.offered_slots.push_back(slot);
  }
  if (out.point == core::DecisionPoint::kDribbleDirection && out.offered_slots.empty()) {
    return Error{where + "no offered slots at a dribble-direction point"};
  }
  out.incarnation = request.incarnation();
  out.reason = request.reason().to_string();
  out.tau = request.tau();
  if (!std::isfinite(out.tau) || out.tau < 0.0 || out.tau > 1.0) {
    return Error{where + "tau outside [0, 1]"};
  }
  out.would_reuse = request.would_reuse();
  out.trial = request.trial();
  out.sim_time_s = request.sim_time_s();
  out.session_time_s = request.session_time_s();
  if (!std::isfinite(out.sim_time_s) || out.sim_time_s < 0.0 ||
      !std::isfinite(out.session_time_s) || out.session_time_s < 0.0) {
    return Error{where + "sim_time_s or session_time_s not a finite non-negative time"};
  }
  out.received_ns = dds::wall_clock_ns();
  return out;
}

Result<station::TrialView> trial_from_msg(const msg::TrialResult& result) {
  const std::string where = "trial result R" + std::to_string(result.robot_id()) + ": ";
  if (result.robot_id() == 0) return Error{where + "robot_id 0"};
  station::TrialView out;
  out.robot_id = result.robot_id();
  out.trial = result.trial();
  // The names the robot and the simulator use (core::Outcome).
  auto outcome = dds::from_msg(result.outcome());
  if (!outcome) return Error{where + outcome.error().message};
  out.outcome = std::string(core::to_string(outcome.value()));
  out.time_s = result.time_s();
  if (!std::isfinite(out.time_s) || out.time_s < 0.0) return Error{where + "time_s not valid"};
  out.fouls = result.fouls();
  out.scenario = result.scenario().to_string();
  return out;
}

Result<station::FeedbackView> feedback_from_msg(const msg::TeacherFeedback& feedback,
                                                const core::DecisionConfig& config) {
  station::FeedbackView out;
  out.robot_id = feedback.robot_id();
  out.request_id = feedback.request_id();
  out.teacher = feedback.teacher_id().to_string();
  if (feedback.verdict() == msg::VERDICT_REVISE) {
    out.revise = true;
    // The robot checks the choice against its request; here it is only shown.
    out.revised.action = feedback.revised().action() == msg::ACTION_SHOOT ? core::Action::kShoot
                                                                          : core::Action::kDribble;
    out.revised.slot = std::clamp<int>(feedback.revised().slot(), -1, config.slot_count - 1);
  } else if (feedback.verdict() != msg::VERDICT_APPROVE) {
    return Error{"answer for R" + std::to_string(out.robot_id) + ": unknown verdict"};
  }
  return out;
}

Result<station::RobotView> robot_from_msg(const msg::RobotStatus& status) {
  const std::string where = "robot status R" + std::to_string(status.robot_id()) + ": ";
  if (status.robot_id() == 0) return Error{where + "robot_id 0"};
  for (const float v : {status.pose_x(), status.pose_y(), status.pose_heading(), status.ball_x(),
                        status.ball_y()}) {
    if (!std::isfinite(v)) return Error{where + "a pose or ball value is not finite"};
  }
  station::RobotView out;
  out.robot_id = status.robot_id();
  out.mode = status.mode().to_string();
  out.fsm_state = status.fsm_state().to_string();
  out.pose_x = status.pose_x();
  out.pose_y = status.pose_y();
  out.pose_heading = status.pose_heading();
  out.ball_seen = status.ball_seen();
  out.ball_x = status.ball_x();
  out.ball_y = status.ball_y();
  out.last_decision = status.last_decision().to_string();
  out.last_decider = status.last_decider().to_string();
  out.corrections_revision = status.corrections_revision();
  out.live_corrections = status.live_corrections();
  out.trial = status.trial();
  out.deadline_misses = status.deadline_misses();
  if (status.goals() > status.trials_ended()) return Error{where + "more goals than trials"};
  if (!std::isfinite(status.last_time_s()) || status.last_time_s() < 0.0F) {
    return Error{where + "last_time_s is not a finite time"};
  }
  out.trials_ended = status.trials_ended();
  out.goals = status.goals();
  out.fouls = status.fouls();
  out.trial_fouls = status.trial_fouls();
  out.last_outcome = status.last_outcome().to_string();
  out.last_time_s = status.last_time_s();
  out.alive = true;
  return out;
}

Result<station::TruthView> truth_from_msg(const msg::WorldTruth& truth) {
  const std::string where = "world truth R" + std::to_string(truth.robot_id()) + " #" +
                            std::to_string(truth.request_id()) + ": ";
  station::TruthView out;
  out.robot_id = truth.robot_id();
  out.request_id = truth.request_id();
  out.scenario = truth.scenario().to_string();
  out.attacker_x = truth.attacker_x();
  out.attacker_y = truth.attacker_y();
  out.attacker_heading = truth.attacker_heading();
  out.ball_x = truth.ball_x();
  out.ball_y = truth.ball_y();
  out.elapsed_s = truth.elapsed_s();
  out.time_limit_s = truth.time_limit_s();
  out.seed = truth.seed();
  if (truth.defender_x().size() > dds::kMaxDefenders) {
    return Error{where + std::to_string(truth.defender_x().size()) +
                 " defenders, more than the bound " + std::to_string(dds::kMaxDefenders)};
  }
  if (truth.defender_x().size() != truth.defender_y().size()) {
    return Error{where + "defender_x and defender_y differ in length"};
  }
  out.defender_x.assign(truth.defender_x().begin(), truth.defender_x().end());
  out.defender_y.assign(truth.defender_y().begin(), truth.defender_y().end());
  auto finite = [](double v) { return std::isfinite(v); };
  bool ok = finite(out.attacker_x) && finite(out.attacker_y) && finite(out.attacker_heading) &&
            finite(out.ball_x) && finite(out.ball_y) && finite(out.elapsed_s) &&
            finite(out.time_limit_s);
  for (std::size_t i = 0; i < out.defender_x.size(); ++i) {
    ok = ok && finite(out.defender_x[i]) && finite(out.defender_y[i]);
  }
  if (!ok) return Error{where + "a value is not finite"};
  return out;
}

msg::TeacherFeedback feedback_to_msg(const station::Answer& answer, const std::string& teacher_id) {
  msg::TeacherFeedback out;
  out.robot_id(answer.robot_id);
  out.request_id(answer.request_id);
  out.incarnation(answer.incarnation);
  out.verdict(answer.revise ? msg::VERDICT_REVISE : msg::VERDICT_APPROVE);
  out.revised(dds::to_msg(answer.revise ? answer.revised : core::Choice{}));
  out.teacher_id(teacher_id);
  return out;
}

}  // namespace cdemo::station_link
