#include "cdemo/teacher_link/robot_status_publisher.hpp"

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"

namespace cdemo::teacher_link {
namespace {

std::string bounded(const std::string& text, std::size_t limit) {
  return text.size() <= limit ? text : text.substr(0, limit);
}

}  // namespace

void record_decision(RobotStatusInfo& status, const core::Decision& decision) {
  status.last_decision = core::describe(decision.point, decision.final_choice);
  status.last_decider = std::string(core::to_string(decision.source));
}

RobotStatusPublisher::RobotStatusPublisher(dds::Participant& participant)
    : writer_(std::make_unique<dds::Writer<msg::RobotStatusPubSubType>>(
          participant, dds::kRobotStatusTopic, dds::kStatusWriterProfile)) {}

RobotStatusPublisher::~RobotStatusPublisher() = default;

Result<void> RobotStatusPublisher::publish(const RobotStatusInfo& status) {
  if (status.robot_id == 0) return Error{"robot status: robot_id must be > 0"};
  msg::RobotStatus out;
  out.robot_id(status.robot_id);
  out.mode(bounded(status.mode, 16));
  out.fsm_state(bounded(status.fsm_state, 32));
  out.pose_x(static_cast<float>(status.pose.x));
  out.pose_y(static_cast<float>(status.pose.y));
  out.pose_heading(static_cast<float>(status.pose.heading));
  out.ball_seen(status.ball_seen);
  out.ball_x(static_cast<float>(status.ball.x()));
  out.ball_y(static_cast<float>(status.ball.y()));
  out.last_decision(bounded(status.last_decision, 64));
  out.last_decider(bounded(status.last_decider, 64));
  out.corrections_revision(status.corrections_revision);
  out.live_corrections(status.live_corrections);
  out.trial(status.trial);
  out.deadline_misses(status.deadline_misses);
  out.pending_corrections(status.pending_corrections);
  out.store_reachable(status.store_reachable);
  out.trials_ended(status.trials_ended);
  out.goals(status.goals);
  out.fouls(status.fouls);
  out.trial_fouls(status.trial_fouls);
  out.last_outcome(status.last_outcome.substr(0, 16));
  out.last_time_s(status.last_time_s);
  out.time_ns(dds::wall_clock_ns());
  if (!writer_->write(out)) {
    return Error{"robot status: write failed for robot " + std::to_string(status.robot_id)};
  }
  return ok_result();
}

}  // namespace cdemo::teacher_link
