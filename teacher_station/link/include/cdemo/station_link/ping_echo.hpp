#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <memory>

#include "cdemo/dds/participant.hpp"

namespace cdemo::station_link {

// Answers every DecisionRequest on dds::kPingTopic with a TeacherFeedback of the same
// robot and request id on dds::kPongTopic, on the DDS thread, with no validation, queue
// or policy: the bare Fast DDS request/reply the teacher round trip is measured
// against, in the station's own process, participant and profile.
class PingEcho {
 public:
  // Throws std::runtime_error when the DDS entities cannot be made.
  explicit PingEcho(dds::Participant& participant);
  ~PingEcho();
  PingEcho(const PingEcho&) = delete;
  PingEcho& operator=(const PingEcho&) = delete;

 private:
  std::unique_ptr<dds::Writer<msg::TeacherFeedbackPubSubType>> writer_;
  std::unique_ptr<dds::Reader<msg::DecisionRequestPubSubType>> reader_;
};

}  // namespace cdemo::station_link
