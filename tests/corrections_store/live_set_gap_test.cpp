// LiveCorrectionSet against a scripted store in this process, over real DDS: the
// corrections stream keeps no history (docs/topics.md), so the set must notice a
// missing revision and fetch it with a catch-up, and must not trust revisions ahead
// of what the store says it has.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
constexpr std::uint64_t kStoreUuid = 0x5eed5eedULL;

dds::DdsOptions options() {
  dds::DdsOptions o;
  o.domain_id = test::unique_domain_id();
  return o;
}

msg::Correction version(std::uint64_t revision) {
  core::DecisionConfig config;
  core::Correction c;
  c.id = revision;  // one new correction per revision
  c.revision = revision;
  c.state = core::make_open_state(config, 0.01F * static_cast<float>(revision), 2.0F);
  c.choice = core::Choice{core::Action::kShoot, -1};
  auto sample = dds::to_msg(c);
  sample.store_uuid(kStoreUuid);
  return sample;
}

// The store's side of the protocol, scripted: a status, the stream, and catch-ups
// answered from `held`.
class ScriptedStore {
 public:
  explicit ScriptedStore(const dds::DdsOptions& o)
      : participant_(o, "scripted_store"),
        status_(participant_, dds::kStoreStatusTopic, dds::kStoreStatusWriterProfile),
        stream_(participant_, dds::kCorrectionsTopic, dds::kCorrectionsWriterProfile),
        pages_(participant_, dds::kCatchUpCorrectionsTopic, dds::kCommandWriterProfile),
        replies_(participant_, dds::kCorrectionReplyTopic, dds::kCommandWriterProfile),
        requests_(participant_, dds::kCatchUpTopic, dds::kCommandReaderProfile,
                  [this](const msg::CatchUpRequest& r, const auto&) { answer(r); }) {}

  void publish_status(std::uint64_t revision) {
    msg::StoreStatus s;
    s.store_id(1);
    s.store_uuid(kStoreUuid);
    s.revision(revision);
    s.live_count(static_cast<std::uint32_t>(revision));
    s.health(msg::STORE_HEALTHY);
    ASSERT_TRUE(status_.write(s));
    std::lock_guard lock(mutex_);
    revision_ = revision;
  }
  // The store now holds `revision` without saying so in a status; a catch-up answers
  // up to it, sending its versions only if `send_pages` (else the reply comes alone,
  // as when the versions are still on their way).
  void hold(std::uint64_t revision, bool send_pages) {
    std::lock_guard lock(mutex_);
    revision_ = revision;
    send_pages_ = send_pages;
  }
  void stream(std::uint64_t revision) { ASSERT_TRUE(stream_.write(version(revision))); }
  [[nodiscard]] std::vector<std::uint64_t> asked_from() {
    std::lock_guard lock(mutex_);
    return asked_from_;
  }
  [[nodiscard]] int matched_stream_readers() const { return stream_.matched(); }

 private:
  void answer(const msg::CatchUpRequest& r) {
    std::uint64_t upto = 0;
    bool pages = true;
    {
      std::lock_guard lock(mutex_);
      asked_from_.push_back(r.from_revision());
      upto = revision_;
      pages = send_pages_;
    }
    for (std::uint64_t rev = r.from_revision() + 1; pages && rev <= upto; ++rev) {
      msg::CatchUpCorrection page;
      page.client_id(r.client_id());
      page.request_id(r.request_id());
      page.incarnation(r.incarnation());
      page.revision(rev);
      page.version(version(rev));
      (void)pages_.write(page);
    }
    msg::CorrectionReply reply;
    reply.client_id(r.client_id());
    reply.request_id(r.request_id());
    reply.incarnation(r.incarnation());
    reply.status(msg::REPLY_COMMITTED);
    reply.revision(upto);
    (void)replies_.write(reply);
  }

  dds::Participant participant_;
  dds::Writer<msg::StoreStatusPubSubType> status_;
  dds::Writer<msg::CorrectionPubSubType> stream_;
  dds::Writer<msg::CatchUpCorrectionPubSubType> pages_;
  dds::Writer<msg::CorrectionReplyPubSubType> replies_;
  std::mutex mutex_;
  std::uint64_t revision_ = 0;
  bool send_pages_ = true;
  std::vector<std::uint64_t> asked_from_;
  dds::Reader<msg::CatchUpRequestPubSubType> requests_;
};

store_client::LiveSetOptions quick() {
  store_client::LiveSetOptions o;
  o.gap_grace = 300ms;
  return o;
}

TEST(LiveSetGaps, AMissingRevisionIsFetchedWithACatchUpFromTheLastContiguousOne) {
  const auto o = options();
  ScriptedStore store(o);
  dds::Participant robot(o, "robot");
  store_client::LiveCorrectionSet live(robot, 77, core::DecisionConfig{}, "", quick());
  store.publish_status(0);
  ASSERT_TRUE(test::wait_until([&] { return store.matched_stream_readers() > 0; }, 10s));
  ASSERT_TRUE(test::wait_until([&] { return !store.asked_from().empty(); }, 10s));
  // Revisions 1, 2, 4, 5 on the stream; 3 never comes on it.
  for (std::uint64_t rev : {1, 2}) store.stream(rev);
  ASSERT_TRUE(live.wait_for_revision(2, 5s)) << live.revision();
  store.publish_status(5);
  for (std::uint64_t rev : {4, 5}) store.stream(rev);
  ASSERT_TRUE(live.wait_for_revision(5, 10s)) << live.revision();
  EXPECT_EQ(live.size(), 5U);
  const auto asked = store.asked_from();
  EXPECT_EQ(asked.back(), 2U) << "the catch-up starts after the last contiguous revision";
}

TEST(LiveSetGaps, RevisionsAheadOfTheStoreDoNotCountAsHeld) {
  const auto o = options();
  ScriptedStore store(o);
  dds::Participant robot(o, "robot");
  store_client::LiveCorrectionSet live(robot, 78, core::DecisionConfig{}, "", quick());
  store.publish_status(2);
  ASSERT_TRUE(test::wait_until([&] { return store.matched_stream_readers() > 0; }, 10s));
  ASSERT_TRUE(live.wait_for_revision(2, 10s)) << live.revision();
  store.stream(9);  // ahead of a gap: applied, but revision() stays at what is whole
  ASSERT_TRUE(test::wait_until([&] { return live.size() == 3U; }, 5s)) << live.size();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(live.revision(), 2U);
}

// Issue 25: the reproducible ask mode syncs its set after every answer. A sync asks
// the store after it is called and returns once the versions up to the store's answer
// are applied here, not when the reply alone has come.
TEST(LiveSetSync, ASyncWaitsForTheVersionsNotJustTheStoresReply) {
  const auto o = options();
  ScriptedStore store(o);
  dds::Participant robot(o, "robot");
  store_client::LiveCorrectionSet live(robot, 79, core::DecisionConfig{}, "", quick());
  store.publish_status(0);
  ASSERT_TRUE(test::wait_until([&] { return store.matched_stream_readers() > 0; }, 10s));
  ASSERT_TRUE(test::wait_until([&] { return !store.asked_from().empty(); }, 10s));
  const std::size_t asked_before = store.asked_from().size();
  store.hold(2, false);
  std::atomic<bool> done{false};
  bool synced = false;
  std::thread syncing([&] {
    synced = live.sync_with_store(10s);
    done = true;
  });
  ASSERT_TRUE(test::wait_until([&] { return store.asked_from().size() > asked_before; }, 5s))
      << "the sync did not ask the store";
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(done.load()) << "returned on the reply, before the versions came";
  EXPECT_EQ(live.revision(), 0U);
  store.stream(1);
  store.stream(2);
  syncing.join();
  EXPECT_TRUE(synced);
  EXPECT_EQ(live.size(), 2U);
  EXPECT_EQ(store.asked_from().back(), 0U);
}

TEST(LiveSetSync, ASyncBringsWhatTheStoreHoldsWhenItIsCalled) {
  const auto o = options();
  ScriptedStore store(o);
  dds::Participant robot(o, "robot");
  store_client::LiveCorrectionSet live(robot, 80, core::DecisionConfig{}, "", quick());
  store.publish_status(0);
  ASSERT_TRUE(test::wait_until([&] { return store.matched_stream_readers() > 0; }, 10s));
  ASSERT_TRUE(test::wait_until([&] { return !store.asked_from().empty(); }, 10s));
  store.hold(3, true);  // committed, but neither streamed nor in a status yet
  ASSERT_TRUE(live.sync_with_store(10s));
  EXPECT_EQ(live.revision(), 3U);
  EXPECT_EQ(live.size(), 3U);
}

}  // namespace
}  // namespace cdemo
