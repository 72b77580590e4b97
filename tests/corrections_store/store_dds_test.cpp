// The store binary as a child process, its clients in this process, over DDS on loopback.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

using store_client::LiveCorrectionSet;
using store_client::StoreClient;
using store_client::SubmitOutcome;
using Status = SubmitOutcome::Status;

class StoreDdsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<StoreProcess>(dir_, db_, "store");
    participant_ = std::make_unique<dds::Participant>(dds_options(), "store_dds_test");
    client_ = std::make_unique<StoreClient>(*participant_, 11, config_);
    ASSERT_TRUE(client_->wait_for_store(10s)) << store_->process().stderr_text();
  }
  void TearDown() override {
    client_.reset();
    participant_.reset();
    if (store_) {
      EXPECT_EQ(store_->process().stop(SIGTERM, 5s), 0) << store_->process().stderr_text();
    }
  }
  SubmitOutcome add(const core::ObservedState& state, core::Action action) {
    return client_->add(core::DecisionPoint::kAction, state, core::Choice{action, -1}, 3, "teacher",
                        5s);
  }

  test::TempDir dir_;
  std::string db_ = dir_.file("data/corrections.db");
  core::DecisionConfig config_;
  std::mt19937_64 rng_{7};
  std::unique_ptr<StoreProcess> store_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<StoreClient> client_;
};

TEST_F(StoreDdsTest, CommitsAValidSubmissionAndRejectsBadOnesWithAReason) {
  const auto ok = add(random_state(rng_, config_), core::Action::kDribble);
  ASSERT_TRUE(ok.accepted()) << ok.reason;
  EXPECT_EQ(ok.revision, 1U);
  EXPECT_EQ(ok.correction_id, 1U);

  auto state = random_state(rng_, config_);
  state.slot_dist.resize(11);
  state.goal_flags.resize(11);
  auto bad = add(state, core::Action::kShoot);
  EXPECT_EQ(bad.status, Status::kRejected);
  EXPECT_NE(bad.reason.find("slot"), std::string::npos) << bad.reason;

  state = random_state(rng_, config_);
  state.slot_dist[2] = std::numeric_limits<float>::infinity();
  bad = add(state, core::Action::kShoot);
  EXPECT_EQ(bad.status, Status::kRejected);
  EXPECT_NE(bad.reason.find("slot_dist[2]"), std::string::npos) << bad.reason;

  bad = client_->add(core::DecisionPoint::kDribbleDirection, random_state(rng_, config_),
                     core::Choice{core::Action::kDribble, 40}, 3, "t", 5s);
  EXPECT_EQ(bad.status, Status::kRejected);
  EXPECT_NE(bad.reason.find("choice.slot"), std::string::npos) << bad.reason;

  // An enumeration value no client library would send.
  msg::CorrectionSubmit raw;
  raw.op(static_cast<msg::ChangeOp>(42));
  bad = client_->submit(raw, 5s);
  EXPECT_EQ(bad.status, Status::kRejected);
  EXPECT_NE(bad.reason.find("op"), std::string::npos) << bad.reason;

  bad = client_->retract(99, "t", 5s);
  EXPECT_EQ(bad.status, Status::kRejected);
  EXPECT_NE(bad.reason.find("no correction 99"), std::string::npos) << bad.reason;

  // Nothing of the rejected ones was stored; the store is still there.
  const auto next = add(random_state(rng_, config_), core::Action::kShoot);
  EXPECT_TRUE(next.accepted());
  EXPECT_EQ(next.revision, 2U);
}

TEST_F(StoreDdsTest, ARepeatedRequestIdIsAnsweredWithTheOriginalRevision) {
  msg::CorrectionSubmit s;
  s.request_id(555);
  s.op(msg::OP_ADD);
  s.point(msg::DECISION_ACTION);
  s.state(dds::to_msg(random_state(rng_, config_)));
  s.choice(dds::to_msg(core::Choice{core::Action::kShoot, -1}));
  const auto first = client_->submit(s, 5s);
  ASSERT_TRUE(first.accepted());
  ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  // As if the first reply had been lost: the same request again.
  const auto again = client_->submit(s, 5s);
  EXPECT_EQ(again.status, Status::kDuplicate);
  EXPECT_EQ(again.revision, first.revision);
  EXPECT_EQ(again.correction_id, first.correction_id);

  LiveCorrectionSet live(*participant_, 12, config_, "");
  ASSERT_TRUE(live.wait_for_revision(2, 5s));
  EXPECT_EQ(live.size(), 2U);
}

TEST_F(StoreDdsTest, AConflictIsCommittedAndReportedInTheReplyAndInList) {
  const auto state = random_state(rng_, config_);
  const auto first = add(state, core::Action::kShoot);
  ASSERT_TRUE(first.accepted());
  const auto second = add(state, core::Action::kDribble);
  ASSERT_TRUE(second.accepted());
  EXPECT_EQ(second.conflicts, (std::vector<std::uint64_t>{first.correction_id}));
  const auto listed = run_store_command(dir_, {"list", "--db", db_}, "list");
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(listed.out.find("1 conflicting pairs"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("CONFLICTS with 2"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("CONFLICTS with 1"), std::string::npos) << listed.out;
  // The teacher resolves it; the robots see the retraction.
  LiveCorrectionSet live(*participant_, 12, config_, "");
  ASSERT_TRUE(live.wait_for_revision(2, 5s));
  const auto retracted = client_->retract(first.correction_id, "teacher", 5s);
  ASSERT_TRUE(retracted.accepted());
  ASSERT_TRUE(live.wait_for_revision(3, 5s));
  EXPECT_EQ(live.size(), 1U);
  const auto match = live.best_match(core::DecisionPoint::kAction, state);
  ASSERT_TRUE(match);
  EXPECT_EQ(match->correction_id, second.correction_id);
}

TEST_F(StoreDdsTest, ALateJoinerReceivesTheWholeLiveSetAndThenEveryChange) {
  for (int i = 0; i < 40; ++i)
    ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  ASSERT_TRUE(client_->retract(5, "t", 5s).accepted());
  ASSERT_TRUE(client_->supersede(6, core::Choice{core::Action::kDribble, -1}, "t", 5s).accepted());
  LiveCorrectionSet live(*participant_, 12, config_, "");
  ASSERT_TRUE(live.wait_for_revision(42, 5s)) << live.revision();
  EXPECT_EQ(live.size(), 39U);
  std::atomic<int> changes{0};
  live.on_change([&](const core::Correction&) { ++changes; });
  const auto more = add(random_state(rng_, config_), core::Action::kDribble);
  ASSERT_TRUE(live.wait_for_revision(more.revision, 5s));
  EXPECT_EQ(live.size(), 40U);
  EXPECT_EQ(changes.load(), 1);
  // A stale supersede (the teacher saw an older revision) is refused.
  const auto stale = client_->supersede(6, core::Choice{core::Action::kShoot, -1}, "t", 5s, 6);
  EXPECT_EQ(stale.status, Status::kRejected);
  EXPECT_NE(stale.reason.find("target_revision"), std::string::npos) << stale.reason;
}

TEST_F(StoreDdsTest, ACatchUpGoesOnlyToTheRobotThatAskedForIt) {
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  // A robot already up to date, reading the shared topic.
  dds::Participant bystander(dds_options(), "bystander");
  std::atomic<int> shared_samples{0};
  dds::Reader<msg::CorrectionPubSubType> reader(
      bystander, dds::kCorrectionsTopic, dds::kCorrectionsReaderProfile,
      [&](const msg::Correction&, const auto&) { ++shared_samples; });
  ASSERT_TRUE(test::wait_until([&] { return shared_samples.load() == 5; }, 5s));
  // A robot with nothing asks for everything.
  LiveCorrectionSet robot(*participant_, 31, config_, "");
  ASSERT_TRUE(robot.wait_for_revision(5, 5s));
  ASSERT_TRUE(test::wait_until([&] { return robot.catch_ups() >= 1; }, 5s));
  std::this_thread::sleep_for(200ms);  // a republication would have arrived by now
  EXPECT_EQ(shared_samples.load(), 5);
}

// A catch-up of more than a page (1,000) comes in pages, each answered with `more`
// until the last; every version arrives once, and the robot's live set is whole.
TEST_F(StoreDdsTest, ALongCatchUpComesInPagesAndMissesNothing) {
  constexpr int kCorrections = 2300;
  for (int i = 0; i < kCorrections; ++i) {
    client_->add_async(core::DecisionPoint::kAction, random_state(rng_, config_),
                       core::Choice{core::Action::kShoot, -1}, 3, "teacher");
  }
  ASSERT_TRUE(client_->wait_idle(60s));
  dds::Participant asker(dds_options(), "asker");
  std::atomic<int> versions{0};
  std::atomic<int> pages_with_more{0};
  std::atomic<int> last_pages{0};
  std::atomic<std::uint64_t> next_from{0};
  constexpr std::uint32_t kAsker = 77;
  dds::Reader<msg::CatchUpCorrectionPubSubType> catch_up_reader(
      asker, dds::kCatchUpCorrectionsTopic, dds::kCommandReaderProfile,
      [&](const msg::CatchUpCorrection&, const auto&) { ++versions; }, {}, kAsker);
  dds::Reader<msg::CorrectionReplyPubSubType> reply_reader(
      asker, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
      [&](const msg::CorrectionReply& reply, const auto&) {
        if (reply.more()) {
          ++pages_with_more;
          next_from = reply.revision();
        } else {
          ++last_pages;
        }
      },
      {}, kAsker);
  dds::Writer<msg::CatchUpRequestPubSubType> writer(asker, dds::kCatchUpTopic,
                                                    dds::kCommandWriterProfile);
  ASSERT_TRUE(test::wait_until(
      [&] {
        return writer.matched() > 0 && reply_reader.matched() > 0 && catch_up_reader.matched() > 0;
      },
      10s));
  std::uint64_t request_id = 1;
  auto ask = [&](std::uint64_t from) {
    msg::CatchUpRequest request;
    request.client_id(kAsker);
    request.request_id(request_id++);
    request.from_revision(from);
    ASSERT_TRUE(writer.write(request));
  };
  ask(0);
  for (int page = 1; page <= 2; ++page) {
    ASSERT_TRUE(test::wait_until([&] { return pages_with_more.load() == page; }, 10s))
        << "page " << page;
    EXPECT_EQ(versions.load(), 1000 * page);
    ask(next_from.load());
  }
  ASSERT_TRUE(test::wait_until([&] { return last_pages.load() == 1; }, 10s));
  EXPECT_EQ(versions.load(), kCorrections);
  // A robot that asks from revision 0 pages through on its own and ends whole.
  LiveCorrectionSet robot(*participant_, 31, config_, "");
  ASSERT_TRUE(robot.wait_for_revision(kCorrections, 20s));
  ASSERT_TRUE(test::wait_until([&] { return robot.catch_ups() >= 1; }, 20s));
  EXPECT_EQ(robot.size(), static_cast<std::size_t>(kCorrections));
}

TEST_F(StoreDdsTest, ARestartedRobotLoadsItsCacheAndCatchesUp) {
  const std::string cache = dir_.file("robot/cache.json");
  std::filesystem::create_directories(dir_.file("robot"));
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  {
    LiveCorrectionSet robot(*participant_, 21, config_, cache);
    ASSERT_TRUE(robot.wait_for_revision(5, 5s));
  }
  auto cached = formats::read_corrections_file(cache, config_);
  ASSERT_TRUE(cached.ok()) << cached.error().message;
  EXPECT_EQ(cached.value().revision, 5U);
  EXPECT_EQ(cached.value().corrections.size(), 5U);

  // While the robot is away: two more, one retracted.
  ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  ASSERT_TRUE(client_->retract(2, "t", 5s).accepted());

  // No store: the robot works from its cache alone.
  EXPECT_EQ(store_->process().stop(SIGTERM, 5s), 0);
  store_.reset();
  {
    dds::DdsOptions other = dds_options();
    other.partition = "no_store_here";  // matches nothing the store writes
    dds::Participant alone(other, "robot_alone");
    LiveCorrectionSet robot(alone, 21, config_, cache);
    EXPECT_EQ(robot.revision(), 5U);
    EXPECT_EQ(robot.size(), 5U);
  }
  // The store comes back; the robot restarts from its cache and catches up.
  store_ = std::make_unique<StoreProcess>(dir_, db_, "store2");
  LiveCorrectionSet robot(*participant_, 21, config_, cache);
  EXPECT_GE(robot.size(), 5U);
  ASSERT_TRUE(robot.wait_for_revision(8, 10s)) << robot.revision();
  ASSERT_TRUE(test::wait_until([&] { return robot.catch_ups() >= 1; }, 10s));
  EXPECT_EQ(robot.size(), 6U);
  for (const auto& c : robot.snapshot()) EXPECT_NE(c.id, 2U);
  ASSERT_TRUE(robot.flush_cache().ok());
  EXPECT_EQ(formats::read_corrections_file(cache, config_).value().revision, 8U);
}

TEST_F(StoreDdsTest, AsyncSubmissionsSurviveAStoreRestart) {
  store_client::StoreClient robot(*participant_, 31, config_);
  store_client::StoreStatusMonitor monitor(*participant_);
  ASSERT_TRUE(monitor.wait_reachable(10s));
  EXPECT_EQ(monitor.health(), "healthy");
  EXPECT_EQ(store_->process().stop(SIGKILL, 5s), 128 + SIGKILL);
  store_.reset();
  for (int i = 0; i < 10; ++i) {
    robot.add_async(core::DecisionPoint::kAction, random_state(rng_, config_),
                    core::Choice{core::Action::kShoot, -1}, 31, "robot");
  }
  EXPECT_EQ(robot.pending(), 10U);
  store_ = std::make_unique<StoreProcess>(dir_, db_, "store2");
  ASSERT_TRUE(robot.wait_idle(20s)) << robot.pending();
  LiveCorrectionSet live(*participant_, 12, config_, "");
  ASSERT_TRUE(live.wait_for_revision(10, 5s)) << live.revision();
  EXPECT_EQ(live.size(), 10U);
  ASSERT_TRUE(test::wait_until([&] { return monitor.revision() == 10; }, 5s));
  EXPECT_EQ(monitor.live_count(), 10U);
}

}  // namespace
}  // namespace cdemo::store_test
