// The store binary as a child process, its clients in this process, over DDS on loopback.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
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

// Supersede, retract and revert are teacher commands: on cdemo/correction_submit, the
// topic a robot may publish, the store answers them REJECTED and changes nothing; on
// cdemo/teacher_command (where StoreClient sends them) they commit. Issue 26: a
// robot's supersede on correction_submit was committed.
TEST_F(StoreDdsTest, SupersedeRetractAndRevertAreRefusedOnTheSubmissionTopic) {
  const auto added = add(random_state(rng_, config_), core::Action::kDribble);
  ASSERT_TRUE(added.accepted()) << added.reason;
  constexpr std::uint32_t kRogue = 77;
  std::mutex mutex;
  std::map<std::uint64_t, msg::CorrectionReply> replies;
  dds::Reader<msg::CorrectionReplyPubSubType> reader(
      *participant_, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
      [&](const msg::CorrectionReply& r, const auto&) {
        std::lock_guard lock(mutex);
        replies.emplace(r.request_id(), r);
      },
      {}, kRogue);
  dds::Writer<msg::CorrectionSubmitPubSubType> writer(*participant_, dds::kCorrectionSubmitTopic,
                                                      dds::kCommandWriterProfile);
  std::uint64_t next_request = 0;
  for (const auto op : {msg::OP_RETRACT, msg::OP_REVERT, msg::OP_SUPERSEDE}) {
    const auto choice = op == msg::OP_SUPERSEDE
                            ? std::optional<core::Choice>(core::Choice{core::Action::kShoot, -1})
                            : std::nullopt;
    auto sample = StoreClient::make_change(op, added.correction_id, 0, choice, "robot");
    sample.client_id(kRogue);
    sample.incarnation(0xbad);
    sample.request_id(++next_request);
    std::optional<msg::CorrectionReply> reply;
    for (int i = 0; i < 50 && !reply; ++i) {
      if (writer.matched() > 0 && reader.matched() > 0) {
        ASSERT_TRUE(writer.write(sample));
      }
      std::this_thread::sleep_for(100ms);
      std::lock_guard lock(mutex);
      if (auto it = replies.find(sample.request_id()); it != replies.end()) reply = it->second;
    }
    ASSERT_TRUE(reply.has_value()) << "no reply to op " << op;
    EXPECT_EQ(reply->status(), msg::REPLY_REJECTED);
    EXPECT_NE(reply->reason().to_string().find("teacher command"), std::string::npos)
        << reply->reason().to_string();
  }
  // Nothing changed: the supersede through StoreClient is the next revision.
  const auto superseded = client_->supersede(added.correction_id,
                                             core::Choice{core::Action::kShoot, -1}, "teacher", 5s);
  ASSERT_TRUE(superseded.accepted()) << superseded.reason;
  EXPECT_EQ(superseded.revision, added.revision + 1);
  const auto retracted = client_->retract(added.correction_id, "teacher", 5s);
  ASSERT_TRUE(retracted.accepted()) << retracted.reason;
  EXPECT_EQ(retracted.revision, added.revision + 2);
  const auto reverted = client_->revert(added.revision, "teacher", 5s);
  ASSERT_TRUE(reverted.accepted()) << reverted.reason;
  EXPECT_EQ(reverted.revision, added.revision + 3);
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
  // A robot already up to date, reading the shared stream from before the adds.
  dds::Participant bystander(dds_options(), "bystander");
  std::atomic<int> shared_samples{0};
  dds::Reader<msg::CorrectionPubSubType> reader(
      bystander, dds::kCorrectionsTopic, dds::kCorrectionsReaderProfile,
      [&](const msg::Correction&, const auto&) { ++shared_samples; });
  ASSERT_TRUE(test::wait_until([&] { return reader.matched() > 0; }, 10s));
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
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
  // In chunks: the subject is the catch-up, not how a client with thousands in flight
  // fares against its own writer's quota.
  for (int chunk = 0; chunk < kCorrections; chunk += 230) {
    for (int i = 0; i < 230; ++i) {
      client_->add_async(core::DecisionPoint::kAction, random_state(rng_, config_),
                         core::Choice{core::Action::kShoot, -1}, 3, "teacher");
    }
    ASSERT_TRUE(client_->wait_idle(20s)) << "chunk at " << chunk;
  }
  dds::Participant asker(dds_options(), "asker");
  std::mutex mutex;
  std::set<std::uint64_t> revisions;                      // distinct versions received
  std::map<std::uint64_t, msg::CorrectionReply> replies;  // by request id
  constexpr std::uint32_t kAsker = 77;
  dds::Reader<msg::CatchUpCorrectionPubSubType> catch_up_reader(
      asker, dds::kCatchUpCorrectionsTopic, dds::kCommandReaderProfile,
      [&](const msg::CatchUpCorrection& c, const auto&) {
        std::lock_guard lock(mutex);
        revisions.insert(c.revision());
      },
      {}, kAsker);
  dds::Reader<msg::CorrectionReplyPubSubType> reply_reader(
      asker, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
      [&](const msg::CorrectionReply& reply, const auto&) {
        std::lock_guard lock(mutex);
        replies[reply.request_id()] = reply;
      },
      {}, kAsker);
  dds::Writer<msg::CatchUpRequestPubSubType> writer(asker, dds::kCatchUpTopic,
                                                    dds::kCommandWriterProfile);
  ASSERT_TRUE(test::wait_until(
      [&] {
        return writer.matched() > 0 && reply_reader.matched() > 0 && catch_up_reader.matched() > 0;
      },
      10s));
  // Asks until answered, as a client does: a request written before the store's reader
  // has matched this writer is not delivered (volatile), so one try is not enough.
  std::uint64_t request_id = 1;
  auto ask = [&](std::uint64_t from) -> std::optional<msg::CorrectionReply> {
    for (int attempt = 0; attempt < 20; ++attempt) {
      const std::uint64_t id = request_id++;
      msg::CatchUpRequest request;
      request.client_id(kAsker);
      request.request_id(id);
      request.from_revision(from);
      if (!writer.write(request)) continue;
      const bool answered = test::wait_until(
          [&] {
            std::lock_guard lock(mutex);
            return replies.count(id) > 0;
          },
          1s);
      std::lock_guard lock(mutex);
      if (answered) return replies.at(id);
    }
    return std::nullopt;
  };
  std::uint64_t from = 0;
  int pages = 0;
  for (;;) {
    const auto reply = ask(from);
    ASSERT_TRUE(reply.has_value()) << "no answer to the catch-up from " << from;
    ++pages;
    if (!reply->more()) break;
    ASSERT_LT(pages, 3) << "more than 3 pages for 2300 corrections";
    from = reply->revision();
    std::lock_guard lock(mutex);
    EXPECT_GE(revisions.size(), static_cast<std::size_t>(1000 * pages)) << "page " << pages;
  }
  EXPECT_EQ(pages, 3);
  {
    std::lock_guard lock(mutex);
    EXPECT_EQ(revisions.size(), static_cast<std::size_t>(kCorrections));
  }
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

// A wall clock that tests set and step back.
class SteppedClock final : public store_client::WallClock {
 public:
  explicit SteppedClock(std::int64_t start) : now_(start) {}
  [[nodiscard]] std::int64_t now_ns() const override { return now_.load(); }
  void set(std::int64_t ns) { now_.store(ns); }

 private:
  std::atomic<std::int64_t> now_;
};

// A Nao without a real-time clock boots with the same wall-clock time every time:
// a client restarted with its clock stepped back must not reuse its past ids. With
// ids drawn from the clock (the old scheme), the second life's first submission
// came back DUPLICATE of the first life's and was never stored.
TEST_F(StoreDdsTest, AClientRestartedWithItsClockSteppedBackStillStoresANewCorrection) {
  constexpr std::int64_t kBoot = 1'000'000'000'000'000'000;
  auto clock = std::make_shared<SteppedClock>(kBoot);
  store_client::ClientOptions options;
  options.clock = clock;
  std::uint64_t first_life = 0;
  {
    StoreClient robot(*participant_, 51, config_, options);
    ASSERT_TRUE(robot.wait_for_store(10s));
    first_life = robot.incarnation();
    for (int i = 0; i < 3; ++i) {
      clock->set(kBoot + i * 1000);
      const auto out = robot.add(core::DecisionPoint::kAction, random_state(rng_, config_),
                                 core::Choice{core::Action::kShoot, -1}, 5, "t", 5s);
      ASSERT_EQ(out.status, Status::kCommitted) << out.reason;
    }
  }
  clock->set(kBoot);  // the same client id, its clock back where it started
  StoreClient again(*participant_, 51, config_, options);
  ASSERT_TRUE(again.wait_for_store(10s));
  EXPECT_NE(again.incarnation(), first_life);
  const auto out = again.add(core::DecisionPoint::kAction, random_state(rng_, config_),
                             core::Choice{core::Action::kShoot, -1}, 5, "t", 5s);
  EXPECT_EQ(out.status, Status::kCommitted) << to_string(out.status) << " " << out.reason;
  EXPECT_EQ(out.revision, 4U);
  LiveCorrectionSet live(*participant_, 52, config_, "");
  ASSERT_TRUE(live.wait_for_revision(4, 5s)) << live.revision();
  EXPECT_EQ(live.size(), 4U);
}

// The robot's cache is tied to the identity of the store it came from: a recreated
// database (new store_uuid) wins over it, even where its revisions are lower.
TEST_F(StoreDdsTest, ARobotWithACacheFromAnOldStoreEndsWithExactlyTheNewStoresSet) {
  const std::string cache = dir_.file("robot/cache.json");
  std::filesystem::create_directories(dir_.file("robot"));
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(add(random_state(rng_, config_), core::Action::kShoot).accepted());
  std::uint64_t old_uuid = 0;
  {
    LiveCorrectionSet robot(*participant_, 61, config_, cache);
    ASSERT_TRUE(robot.wait_for_revision(5, 5s));
    ASSERT_TRUE(test::wait_until([&] { return robot.store_uuid() != 0; }, 5s));
    old_uuid = robot.store_uuid();
  }
  ASSERT_EQ(formats::read_corrections_file(cache, config_).value().store_uuid, old_uuid);

  // The store's database is recreated: a new file, two other corrections.
  EXPECT_EQ(store_->process().stop(SIGTERM, 5s), 0);
  store_ = std::make_unique<StoreProcess>(dir_, dir_.file("data/recreated.db"), "store2");
  ASSERT_TRUE(client_->wait_for_store(10s));
  std::vector<core::ObservedState> fresh;
  for (int i = 0; i < 2; ++i) {
    fresh.push_back(random_state(rng_, config_));
    ASSERT_TRUE(add(fresh.back(), core::Action::kDribble).accepted());
  }

  LiveCorrectionSet robot(*participant_, 62, config_, cache);
  ASSERT_TRUE(test::wait_until(
      [&] { return robot.store_uuid() != old_uuid && robot.size() == 2 && robot.revision() == 2; },
      10s))
      << "size " << robot.size() << ", revision " << robot.revision();
  std::this_thread::sleep_for(300ms);  // nothing of the old store comes back
  const auto held = robot.snapshot();
  ASSERT_EQ(held.size(), 2U);
  for (std::size_t i = 0; i < held.size(); ++i) {
    EXPECT_EQ(held[i].choice.action, core::Action::kDribble);
    EXPECT_EQ(held[i].state.slot_dist, fresh[i].slot_dist);
  }
  ASSERT_TRUE(robot.flush_cache().ok());
  const auto rewritten = formats::read_corrections_file(cache, config_);
  ASSERT_TRUE(rewritten.ok());
  EXPECT_EQ(rewritten.value().store_uuid, robot.store_uuid());
  EXPECT_EQ(rewritten.value().corrections.size(), 2U);
  EXPECT_EQ(rewritten.value().revision, 2U);
}

// A robot's submissions journaled in its outbox reach the store once, across a
// restart of the robot: what the store already has is answered DUPLICATE.
TEST_F(StoreDdsTest, OutboxEntriesAreResubmittedUnderTheirOriginalIdsAndStoredOnce) {
  const std::string outbox = dir_.file("robot/outbox.jsonl");
  std::filesystem::create_directories(dir_.file("robot"));
  store_client::ClientOptions options;
  options.outbox_path = outbox;
  EXPECT_EQ(store_->process().stop(SIGTERM, 5s), 0);
  store_.reset();
  {
    StoreClient robot(*participant_, 71, config_, options);
    for (int i = 0; i < 4; ++i) {
      robot.add_async(core::DecisionPoint::kAction, random_state(rng_, config_),
                      core::Choice{core::Action::kShoot, -1}, 7, "robot");
    }
    EXPECT_EQ(robot.pending(), 4U);
  }  // the robot exits with the store down
  const std::string copy = dir_.file("robot/outbox_copy.jsonl");
  std::filesystem::copy_file(outbox, copy);
  store_ = std::make_unique<StoreProcess>(dir_, db_, "store2");
  {
    StoreClient robot(*participant_, 72, config_, options);
    ASSERT_TRUE(robot.wait_idle(20s)) << robot.pending();
  }
  {
    // As if the robot had died after the store committed, before the journal said so.
    std::filesystem::copy_file(copy, outbox, std::filesystem::copy_options::overwrite_existing);
    StoreClient robot(*participant_, 73, config_, options);
    ASSERT_TRUE(robot.wait_idle(20s)) << robot.pending();
  }
  StoreClient reopened(*participant_, 74, config_, options);
  EXPECT_EQ(reopened.pending(), 0U);
  LiveCorrectionSet live(*participant_, 75, config_, "");
  ASSERT_TRUE(live.wait_for_revision(4, 5s)) << live.revision();
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(live.revision(), 4U);
  EXPECT_EQ(live.size(), 4U);
}

// Issue 14: a monitor next to a running robot_agent never saw the store go. Another
// participant with an AUTOMATIC-liveliness writer (a robot's status) kept the frozen
// store's status writer "alive"; alone, the monitor saw it after the 3 s lease.
TEST_F(StoreDdsTest, AFrozenStoreIsUnreachableEvenWithAnotherStatusWriterAround) {
  auto robot = std::make_unique<dds::Participant>(dds_options(), "robot_like");
  auto robot_status = std::make_unique<dds::Writer<msg::RobotStatusPubSubType>>(
      *robot, dds::kRobotStatusTopic, dds::kStatusWriterProfile);
  msg::RobotStatus sample;
  sample.robot_id(1);
  ASSERT_TRUE(robot_status->write(sample));
  if (std::getenv("CDEMO_TEST_ALONE") != nullptr) {  // the control: the monitor alone
    robot_status.reset();
    robot.reset();
  }
  store_client::StoreStatusMonitor monitor(*participant_);
  ASSERT_TRUE(monitor.wait_reachable(10s));
  const auto before = monitor.incarnations();
  const int pid = store_->process().pid();
  ASSERT_EQ(::kill(pid, SIGSTOP), 0);
  const auto stopped = std::chrono::steady_clock::now();
  // The 3 s lease, plus slack for a loaded machine; the participant lease (4 s) is
  // not what should tell.
  const bool noticed = test::wait_until([&] { return !monitor.reachable(); }, 8s);
  const auto noticed_after = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - stopped);
  ASSERT_EQ(::kill(pid, SIGCONT), 0);
  EXPECT_TRUE(noticed) << "the store was stopped for 8 s and still looked reachable";
  EXPECT_LT(noticed_after, 3800ms) << "noticed after " << noticed_after.count() << " ms";
  std::printf("frozen store noticed after %lld ms\n",
              static_cast<long long>(noticed_after.count()));
  // Continued: reachable again, and counted as a store coming up (live sets catch up).
  ASSERT_TRUE(monitor.wait_reachable(10s));
  EXPECT_GT(monitor.incarnations(), before);
}

}  // namespace
}  // namespace cdemo::store_test
