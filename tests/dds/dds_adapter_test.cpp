#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using cdemo::test::wait_until;
using namespace std::chrono_literals;

dds::DdsOptions options() {
  dds::DdsOptions o;
  o.domain_id = test::unique_domain_id();
  return o;
}

TEST(DdsAdapter, RequestCrossesBetweenParticipantsOnLoopback) {
  dds::Participant a(options(), "writer");
  dds::Participant b(options(), "reader");
  std::mutex mutex;
  std::vector<msg::DecisionRequest> received;
  dds::Reader<msg::DecisionRequestPubSubType> reader(
      b, dds::kDecisionRequestTopic, dds::kCommandReaderProfile,
      [&](const msg::DecisionRequest& r, const auto&) {
        std::lock_guard lock(mutex);
        received.push_back(r);
      });
  dds::Writer<msg::DecisionRequestPubSubType> writer(a, dds::kDecisionRequestTopic,
                                                     dds::kCommandWriterProfile);
  ASSERT_TRUE(wait_until([&] { return writer.matched() > 0; }, 5s));
  core::DecisionConfig config;
  msg::DecisionRequest request;
  request.robot_id(7);
  request.request_id(42);
  request.state(dds::to_msg(core::make_open_state(config, 0.1F, 3.0F)));
  ASSERT_TRUE(writer.write(request));
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard lock(mutex);
        return !received.empty();
      },
      5s));
  std::lock_guard lock(mutex);
  EXPECT_EQ(received[0].robot_id(), 7U);
  EXPECT_EQ(received[0].request_id(), 42U);
  auto state = dds::from_msg(received[0].state(), config);
  ASSERT_TRUE(state.ok()) << state.error().message;
  EXPECT_EQ(state.value().slot_dist.size(), 15U);
}

TEST(DdsAdapter, LateJoinerGetsTransientLocalCorrections) {
  dds::Participant a(options(), "store");
  dds::Writer<msg::CorrectionPubSubType> writer(a, dds::kCorrectionsTopic,
                                                dds::kCorrectionsWriterProfile);
  core::DecisionConfig config;
  for (std::uint64_t id = 1; id <= 50; ++id) {
    core::Correction c;
    c.id = id;
    c.state = core::make_open_state(config, 0.0F, 2.0F);
    c.revision = id;
    ASSERT_TRUE(writer.write(dds::to_msg(c)));
  }
  dds::Participant b(options(), "late");
  std::atomic<int> count{0};
  dds::Reader<msg::CorrectionPubSubType> reader(
      b, dds::kCorrectionsTopic, dds::kCorrectionsReaderProfile,
      [&](const msg::Correction&, const auto&) { ++count; });
  EXPECT_TRUE(wait_until([&] { return count.load() == 50; }, 5s)) << count.load();
}

TEST(DdsConvert, RejectsBadStateFromTheWire) {
  core::DecisionConfig config;
  msg::ObservedState state = dds::to_msg(core::make_open_state(config, 0.0F, 2.0F));
  state.slot_dist().pop_back();
  auto parsed = dds::from_msg(state, config);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.error().message.find("slot_dist has 14"), std::string::npos);
  msg::DecisionChoice choice;
  choice.slot(15);
  EXPECT_FALSE(dds::from_msg(choice, core::DecisionPoint::kDribbleDirection, config).ok());
}

TEST(DdsOptions, RejectsDomainOutOfRange) {
  dds::DdsOptions o;
  o.domain_id = 300;
  EXPECT_THROW(dds::validate(o), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo
