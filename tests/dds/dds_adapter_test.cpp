#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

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

TEST(DdsAdapter, AFilteredReaderGetsOnlyTheSamplesForItsClient) {
  const auto o = options();
  dds::Participant store(o, "store");
  dds::Participant client_a(o, "client_a");
  dds::Participant client_b(o, "client_b");
  std::mutex mutex;
  std::vector<std::uint64_t> got_a;
  std::vector<std::uint64_t> got_b;
  auto collect = [&](std::vector<std::uint64_t>& into) {
    return [&mutex, &into](const msg::CorrectionReply& r, const auto&) {
      std::lock_guard lock(mutex);
      into.push_back(static_cast<std::uint64_t>(r.client_id()) * 1000 + r.request_id());
    };
  };
  using ReplyReader = dds::Reader<msg::CorrectionReplyPubSubType>;
  ReplyReader reader_a(client_a, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
                       collect(got_a), {}, 11);
  ReplyReader reader_b(client_b, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
                       collect(got_b), {}, 22);
  dds::Writer<msg::CorrectionReplyPubSubType> writer(store, dds::kCorrectionReplyTopic,
                                                     dds::kCommandWriterProfile);
  ASSERT_TRUE(wait_until([&] { return writer.matched() == 2; }, 5s));
  std::uint64_t request = 0;
  for (const std::uint32_t client : {11U, 22U, 33U, 11U}) {
    msg::CorrectionReply reply;
    reply.client_id(client);
    reply.request_id(++request);
    ASSERT_TRUE(writer.write(reply));
  }
  ASSERT_TRUE(wait_until(
      [&] {
        std::lock_guard lock(mutex);
        return got_a.size() >= 2 && !got_b.empty();
      },
      5s));
  std::this_thread::sleep_for(100ms);  // anything wrongly delivered would be here by now
  std::lock_guard lock(mutex);
  EXPECT_EQ(got_a, (std::vector<std::uint64_t>{11001, 11004}));
  EXPECT_EQ(got_b, (std::vector<std::uint64_t>{22002}));
}

TEST(DdsFirstField, ReadsTheFirstMemberInEitherByteOrderAndRefusesShortOrUnknownData) {
  const unsigned char little[] = {0x00, 0x01, 0x00, 0x00, 0x78, 0x56, 0x34, 0x12};
  const unsigned char big[] = {0x00, 0x00, 0x00, 0x00, 0x12, 0x34, 0x56, 0x78};
  const unsigned char pl_cdr[] = {0x00, 0x03, 0x00, 0x00, 0x12, 0x34, 0x56, 0x78};
  EXPECT_EQ(dds::first_uint32(little, sizeof little), 0x12345678U);
  EXPECT_EQ(dds::first_uint32(big, sizeof big), 0x12345678U);
  EXPECT_FALSE(dds::first_uint32(pl_cdr, sizeof pl_cdr));
  EXPECT_FALSE(dds::first_uint32(little, 7));
  EXPECT_FALSE(dds::first_uint32(nullptr, 8));
}

// The corrections stream holds nothing for late joiners (they catch up from the
// store, docs/topics.md), so the store's DDS memory does not grow with the set; a
// reader that is there gets every version, in order.
TEST(DdsAdapter, TheCorrectionsStreamKeepsNoHistoryForLateJoiners) {
  dds::Participant a(options(), "store");
  dds::Writer<msg::CorrectionPubSubType> writer(a, dds::kCorrectionsTopic,
                                                dds::kCorrectionsWriterProfile);
  core::DecisionConfig config;
  const auto write = [&](std::uint64_t from, std::uint64_t to) {
    for (std::uint64_t id = from; id <= to; ++id) {
      core::Correction c;
      c.id = id;
      c.state = core::make_open_state(config, 0.0F, 2.0F);
      c.revision = id;
      ASSERT_TRUE(writer.write(dds::to_msg(c)));
    }
  };
  write(1, 50);
  dds::Participant b(options(), "late");
  std::mutex mutex;
  std::vector<std::uint64_t> revisions;
  dds::Reader<msg::CorrectionPubSubType> reader(b, dds::kCorrectionsTopic,
                                                dds::kCorrectionsReaderProfile,
                                                [&](const msg::Correction& c, const auto&) {
                                                  std::lock_guard lock(mutex);
                                                  revisions.push_back(c.revision());
                                                });
  ASSERT_TRUE(wait_until([&] { return writer.matched() > 0 && reader.matched() > 0; }, 10s));
  std::this_thread::sleep_for(300ms);  // a history would have arrived by now
  write(51, 80);
  (void)wait_until(
      [&] {
        std::lock_guard lock(mutex);
        return revisions.size() >= 30;
      },
      5s);
  std::lock_guard lock(mutex);
  ASSERT_EQ(revisions.size(), 30U);
  for (std::size_t i = 0; i < revisions.size(); ++i) EXPECT_EQ(revisions[i], 51 + i);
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

// Issue 14: Fast DDS keeps the first registration of a type name and calls a later one
// "equal", so an unsafe type registered first would silently stand in for the safe
// one, and a malformed sample would end the process. The Participant refuses.
TEST(DdsAdapter, AnUnsafeRegistrationOfATypeNameIsRefused) {
  dds::Participant participant(options(), "p");
  eprosima::fastdds::dds::TypeSupport unsafe(new msg::CorrectionReplyPubSubType());
  ASSERT_EQ(unsafe.register_type(participant.raw()), ReturnCode_t::RETCODE_OK);
  auto make_reader = [&] {
    dds::Reader<msg::CorrectionReplyPubSubType> reader(
        participant, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
        [](const msg::CorrectionReply&, const eprosima::fastdds::dds::SampleInfo&) {});
  };
  EXPECT_THROW(make_reader(), std::logic_error);
  // A type registered safely first is the one every topic uses.
  dds::Participant clean(options(), "q");
  dds::Reader<msg::CorrectionReplyPubSubType> reader(
      clean, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
      [](const msg::CorrectionReply&, const eprosima::fastdds::dds::SampleInfo&) {});
  const auto registered = clean.raw()->find_type("cdemo::msg::CorrectionReply");
  EXPECT_NE(dynamic_cast<const dds::SafeType*>(registered.get()), nullptr);
}

}  // namespace
}  // namespace cdemo
