#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <memory>
#include <string>

#include "cdemo/agent/trial_runner.hpp"
#include "cdemo/dds/participant.hpp"

namespace cdemo::agent {

// Publishes each finished trial on cdemo/trial_result (for experiment drivers and
// dashboards; reliable, keep-last per (robot, trial)).
class TrialResultPublisher {
 public:
  explicit TrialResultPublisher(dds::Participant& participant);
  [[nodiscard]] bool publish(std::uint32_t robot_id, const std::string& mode,
                             const std::string& scenario, const TrialRecord& record);

 private:
  dds::Writer<msg::TrialResultPubSubType> writer_;
};

}  // namespace cdemo::agent
