// One-shot keys (a request, its reply) must not use up the instance limits of a
// long-running writer or reader. Its own executable: it loads a copy of the QoS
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

// The real profiles with 8 instances instead of 100,000.
std::string small_limits_profiles(const test::TempDir& dir) {
  std::ifstream in(dds::resolve_qos_file(dds::DdsOptions{}));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = replace_all(text.str(), "<max_instances>100000</max_instances>",
                                "<max_instances>8</max_instances>");
  xml = replace_all(xml, "<max_samples>200000</max_samples>", "<max_samples>16</max_samples>");
  xml = replace_all(xml, "<max_samples>100000</max_samples>", "<max_samples>8</max_samples>");
  const auto path = dir.file("small_limits.xml");
  std::ofstream(path) << xml;
  return path;
}

TEST(DdsInstances, WriteOnceKeepsSendingFarPastTheInstanceLimitOfBothSides) {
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
  constexpr int kReplies = 50;  // six times the limit of 8 instances
  int failed = 0;
  for (int i = 1; i <= kReplies; ++i) {
    msg::CorrectionReply reply;
    reply.client_id(1);
    reply.request_id(static_cast<std::uint64_t>(i));
    if (!writer.write_once(reply)) ++failed;
    // Bounded: each reply is acknowledged before the next, as a request/reply does.
    (void)test::wait_until([&] { return received.load() >= i; }, 2s);
  }
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(received.load(), kReplies);
}

}  // namespace
}  // namespace cdemo
