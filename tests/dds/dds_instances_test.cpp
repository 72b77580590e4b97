// Requests and replies must not use up the resource limits of a long-running
// writer or reader, whatever their peers write. They are keyless (idl/cdemo.idl),
// so a reader holds one instance. Its own executable: it loads a copy of the QoS
// profiles with limits small enough to reach.
#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <string>

#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

// The real profiles with command histories of 8 samples instead of 4096.
std::string small_limits_profiles(const test::TempDir& dir) {
  std::ifstream in(dds::resolve_qos_file(dds::DdsOptions{}));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = replace_all(text.str(), "<depth>4096</depth>", "<depth>8</depth>");
  xml = replace_all(xml, "<max_samples>4096</max_samples>", "<max_samples>8</max_samples>");
  xml = replace_all(xml, "<max_samples_per_instance>4096</max_samples_per_instance>",
                    "<max_samples_per_instance>8</max_samples_per_instance>");
  const auto path = dir.file("small_limits.xml");
  std::ofstream(path) << xml;
  return path;
}

template <typename PubSubType>
bool has_key() {
  PubSubType type;
  return type.m_isGetKeyDefined;
}

// A keyed request topic let any peer exhaust a reader's max_instances by writing new
// keys (issue 13: the store went deaf at 100,000). Only the status topics have keys;
// the corrections stream has none, so the store's writer holds no instance per id.
TEST(DdsInstances, OnlyStateTopicsHaveKeys) {
  EXPECT_FALSE(has_key<msg::DecisionRequestPubSubType>());
  EXPECT_FALSE(has_key<msg::TeacherFeedbackPubSubType>());
  EXPECT_FALSE(has_key<msg::CorrectionSubmitPubSubType>());
  EXPECT_FALSE(has_key<msg::CorrectionReplyPubSubType>());
  EXPECT_FALSE(has_key<msg::CatchUpRequestPubSubType>());
  EXPECT_FALSE(has_key<msg::CatchUpCorrectionPubSubType>());
  EXPECT_FALSE(has_key<msg::WorldTruthPubSubType>());
  EXPECT_FALSE(has_key<msg::TrialResultPubSubType>());
  EXPECT_FALSE(has_key<msg::CorrectionPubSubType>());
  EXPECT_TRUE(has_key<msg::StoreStatusPubSubType>());
  EXPECT_TRUE(has_key<msg::RobotStatusPubSubType>());
}

TEST(DdsInstances, RepliesKeepFlowingFarPastTheHistoryLimitsOfBothSides) {
  test::TempDir dir;
  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  options.qos_file = small_limits_profiles(dir);
  dds::Participant writer_side(options, "writer");
  dds::Participant reader_side(options, "reader");
  std::atomic<int> received{0};
  dds::Reader<msg::CorrectionReplyPubSubType> reader(
      reader_side, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
      [&](const msg::CorrectionReply&, const auto&) { ++received; });
  dds::Writer<msg::CorrectionReplyPubSubType> writer(writer_side, dds::kCorrectionReplyTopic,
                                                     dds::kCommandWriterProfile);
  ASSERT_TRUE(test::wait_until([&] { return writer.matched() > 0 && reader.matched() > 0; }, 5s));
  // The edited profiles are the ones in use (issue 26: the test never checked, so with
  // the replacements matching nothing it would have passed at 4096).
  const auto writer_qos = writer.raw()->get_qos();
  const auto reader_qos = reader.raw()->get_qos();
  ASSERT_EQ(writer_qos.history().depth, 8);
  ASSERT_EQ(reader_qos.history().depth, 8);
  ASSERT_EQ(writer_qos.resource_limits().max_samples, 8);
  ASSERT_EQ(reader_qos.resource_limits().max_samples, 8);
  constexpr int kReplies = 50;  // six times the histories of 8 samples
  int failed = 0;
  for (int i = 1; i <= kReplies; ++i) {
    msg::CorrectionReply reply;
    reply.client_id(1);
    reply.request_id(static_cast<std::uint64_t>(i));
    if (!writer.write(reply)) ++failed;
    // Bounded: each reply is acknowledged before the next, as a request/reply does.
    (void)test::wait_until([&] { return received.load() >= i; }, 2s);
  }
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(received.load(), kReplies);
}

}  // namespace
}  // namespace cdemo
