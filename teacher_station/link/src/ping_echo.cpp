#include "cdemo/station_link/ping_echo.hpp"

#include "cdemo/dds/topics.hpp"

namespace cdemo::station_link {

PingEcho::PingEcho(dds::Participant& participant) {
  writer_ = std::make_unique<dds::Writer<msg::TeacherFeedbackPubSubType>>(
      participant, dds::kPongTopic, dds::kCommandWriterProfile);
  reader_ = std::make_unique<dds::Reader<msg::DecisionRequestPubSubType>>(
      participant, dds::kPingTopic, dds::kCommandReaderProfile,
      [this](const msg::DecisionRequest& ping, const auto&) {
        // The size of a real answer on the wire: an approval with a teacher id.
        msg::TeacherFeedback pong;
        pong.robot_id(ping.robot_id());
        pong.request_id(ping.request_id());
        pong.verdict(msg::VERDICT_APPROVE);
        pong.teacher_id("ping-echo");
        (void)writer_->write(pong);
      });
}

// The reader first: its callback writes with the writer.
PingEcho::~PingEcho() { reader_.reset(); }

}  // namespace cdemo::station_link
