#include "trial_result_publisher.hpp"

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"

namespace cdemo::agent {

TrialResultPublisher::TrialResultPublisher(dds::Participant& participant)
    : writer_(participant, dds::kTrialResultTopic, dds::kCommandWriterProfile) {}

bool TrialResultPublisher::publish(std::uint32_t robot_id, const std::string& mode,
                                   const std::string& scenario, const TrialRecord& record) {
  msg::TrialResult out;
  out.robot_id(robot_id);
  out.trial(record.trial);
  out.mode(mode.substr(0, 16));
  out.scenario(scenario.substr(0, 64));
  out.outcome(dds::to_msg(record.outcome));
  out.time_s(static_cast<float>(record.time_s));
  out.fouls(static_cast<std::uint32_t>(record.fouls));
  out.decisions(static_cast<std::uint32_t>(record.decisions));
  out.corrections_used(static_cast<std::uint32_t>(record.corrections_used));
  out.teacher_answers(static_cast<std::uint32_t>(record.teacher_answers));
  return writer_.write(out);
}

}  // namespace cdemo::agent
