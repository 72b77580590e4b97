// The etcd engine under failure, on real etcd members (Debian's etcd-server) on free
// loopback ports: two writers on one head, the leader killed mid-burst, the NOSPACE
// alarm, and a reader behind a compacted etcd revision.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>

#include "cdemo/store/etcd_store.hpp"
#include "etcd_fixture.hpp"
#include "store_fixture.hpp"

namespace cdemo::store {
namespace {

using namespace std::chrono_literals;
using store_test::random_state;

class EtcdFailureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (auto why = etcd_test::etcd_unavailable()) GTEST_SKIP() << *why;
  }
  void start(int members, std::int64_t quota = 0) {
    cluster_ = std::make_unique<etcd_test::EtcdCluster>(
        dir_, etcd_test::EtcdCluster::Options{members, quota});
    ASSERT_TRUE(cluster_->wait_ready()) << "etcd did not become ready";
  }
  std::unique_ptr<EtcdStore> open_store(std::chrono::milliseconds call_timeout = 3000ms) {
    EtcdStoreOptions o;
    o.client.endpoints = cluster_->endpoints();
    o.client.call_timeout = call_timeout;
    o.prefix = "/team/";
    auto opened = EtcdStore::open(o);
    EXPECT_TRUE(opened.ok()) << (opened.ok() ? "" : opened.error().message);
    return opened.ok() ? std::move(opened).value() : nullptr;
  }
  ChangeRequest add(std::mt19937_64& rng, std::uint64_t incarnation, std::uint64_t request_id) {
    ChangeRequest r;
    r.client_id = 1;
    r.incarnation = incarnation;
    r.request_id = request_id;
    r.op = ChangeOp::kAdd;
    r.point = core::DecisionPoint::kAction;
    r.state = random_state(rng, config_);
    r.choice = core::Choice{core::Action::kShoot, -1};
    r.author_robot = static_cast<std::uint32_t>(incarnation);
    r.teacher = "t";
    return r;
  }

  test::TempDir dir_;
  core::DecisionConfig config_;
  std::unique_ptr<etcd_test::EtcdCluster> cluster_;
};

// Two gateways on one cluster, the second opened before the first wrote: its commit
// must not land on the head it last saw (seen failing with the head compare removed:
// the second was answered revisions 1..10 over the first's, and check found 10
// corrections for 20 request records).
TEST_F(EtcdFailureTest, TwoWritersNeverCommitOnTheSameHead) {
  start(1);
  auto a = open_store();
  auto b = open_store();
  ASSERT_TRUE(a && b);
  std::mt19937_64 rng(1);
  std::vector<ChangeRequest> first;
  std::vector<ChangeRequest> second;
  for (std::uint64_t i = 1; i <= 10; ++i) first.push_back(add(rng, 11, i));
  for (std::uint64_t i = 1; i <= 10; ++i) second.push_back(add(rng, 22, i));
  for (const auto& o : a->commit(first)) ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted);
  const auto out = b->commit(second);
  for (std::size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(out[i].status, ChangeOutcome::Status::kCommitted) << out[i].reason;
    EXPECT_EQ(out[i].revision, 11 + i);
    EXPECT_EQ(out[i].correction_id, 11 + i);
  }
  ASSERT_TRUE(a->refresh().ok());
  EXPECT_EQ(a->revision(), 20U);
  EXPECT_EQ(a->newest_after(10).size(), 10U);
  auto fresh = open_store();
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->revision(), 20U);
  EXPECT_EQ(fresh->live_count(), 20U);
  EXPECT_EQ(fresh->check(), std::vector<std::string>{});
}

// Three submitting clients (each its own gateway) on a 3-member cluster; the leader is
// SIGKILLed mid-burst and restarted. Every client resubmits what was answered retry
// later (the same request ids), as a robot's outbox does. Seen failing with the head
// compare removed (360 acknowledged requests in 156 revisions: the writers overwrote
// each other's).
TEST_F(EtcdFailureTest, LeaderKilledMidBurstLosesAndDoublesNothing) {
  start(3);
  constexpr int kClients = 3;
  constexpr std::uint64_t kPerClient = 120;
  constexpr std::uint64_t kBatch = 4;
  std::atomic<std::uint64_t> acknowledged{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::uint64_t> ids;  // (inc, req) -> id
  std::vector<std::thread> clients;
  std::atomic<int> retries{0};
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      auto store = open_store(2000ms);
      if (!store) {
        failed = true;
        return;
      }
      std::mt19937_64 rng(static_cast<std::uint64_t>(c) + 100);
      const std::uint64_t incarnation = 1000 + static_cast<std::uint64_t>(c);
      const auto deadline = std::chrono::steady_clock::now() + 120s;
      for (std::uint64_t first = 1; first <= kPerClient && !failed; first += kBatch) {
        std::vector<ChangeRequest> batch;
        for (std::uint64_t i = first; i < first + kBatch; ++i)
          batch.push_back(add(rng, incarnation, i));
        while (!batch.empty()) {
          if (std::chrono::steady_clock::now() > deadline) {
            failed = true;
            return;
          }
          const auto out = store->commit(batch);
          std::vector<ChangeRequest> again;
          for (std::size_t i = 0; i < out.size(); ++i) {
            if (out[i].status == ChangeOutcome::Status::kRetryLater) {
              again.push_back(batch[i]);
              continue;
            }
            if (out[i].status == ChangeOutcome::Status::kRejected) {
              failed = true;
              return;
            }
            std::lock_guard lock(mutex);
            auto [it, inserted] =
                ids.emplace(std::pair{incarnation, batch[i].request_id}, out[i].correction_id);
            if (inserted) {
              ++acknowledged;
            } else if (it->second != out[i].correction_id) {
              failed = true;  // answered with another correction the second time
            }
          }
          if (!again.empty()) {
            ++retries;
            std::this_thread::sleep_for(100ms);
          }
          batch = std::move(again);
        }
      }
    });
  }
  ASSERT_TRUE(test::wait_until([&] { return acknowledged >= kClients * kPerClient / 3; }, 60s));
  const auto leader = cluster_->leader();
  ASSERT_TRUE(leader.has_value());
  const auto killed_at = std::chrono::steady_clock::now();
  cluster_->kill(*leader);
  const auto before_kill = acknowledged.load();
  ASSERT_TRUE(test::wait_until([&] { return acknowledged > before_kill + 3; }, 30s))
      << "no commit after the leader was killed";
  const auto recovered_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                std::chrono::steady_clock::now() - killed_at)
                                .count();
  std::this_thread::sleep_for(500ms);
  cluster_->start(*leader);
  for (auto& t : clients) t.join();
  ASSERT_FALSE(failed) << "a client was rejected, timed out or answered twice differently";
  std::cout << "leader killed: first acknowledged commit after " << recovered_ms << " ms; "
            << retries.load() << " resubmitted batches\n";
  auto check = open_store();
  ASSERT_TRUE(check);
  EXPECT_EQ(ids.size(), kClients * kPerClient);
  std::set<std::uint64_t> distinct;
  for (const auto& [key, id] : ids) distinct.insert(id);
  EXPECT_EQ(distinct.size(), ids.size()) << "two requests were given one correction";
  // 0 doubled: one correction (and one revision) per request; 0 lost: each acknowledged id.
  EXPECT_EQ(check->revision(), kClients * kPerClient);
  EXPECT_EQ(check->live_count(), kClients * kPerClient);
  EXPECT_EQ(check->stats().requests, kClients * kPerClient);
  auto live = check->live_at();
  ASSERT_TRUE(live.ok());
  std::set<std::uint64_t> stored;
  for (const auto& c : live.value()) stored.insert(c.id);
  for (auto id : distinct)
    EXPECT_EQ(stored.count(id), 1U) << "acknowledged correction " << id << " lost";
  EXPECT_EQ(check->check(), std::vector<std::string>{});
}

// A gateway whose member is cut off from the quorum (the other two paused): its commit
// has an unknown outcome that cannot be read back, so it is answered retry later, never
// committed. etcd may still apply it when the quorum is back (the proposal was
// forwarded before the pause: seen here), so the resubmission with the same request id
// is answered with that one correction, and nothing is doubled. Seen failing with an
// unknown outcome taken for committed (acknowledged while cut off).
TEST_F(EtcdFailureTest, AMemberCutOffFromTheQuorumAcknowledgesNothing) {
  start(3);
  EtcdStoreOptions o;
  o.client.endpoints = {cluster_->endpoints()[2]};
  o.client.call_timeout = 1000ms;
  o.resolve_timeout = 3000ms;
  o.prefix = "/team/";
  auto opened = EtcdStore::open(o);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  auto& cut = *opened.value();
  std::mt19937_64 rng(6);
  ASSERT_EQ(cut.commit({add(rng, 8, 1)})[0].status, ChangeOutcome::Status::kCommitted);
  cluster_->pause(0);
  cluster_->pause(1);
  std::mt19937_64 same(7);
  const auto submission = add(same, 8, 2);
  const auto out = cut.commit({submission});
  EXPECT_EQ(out[0].status, ChangeOutcome::Status::kRetryLater) << out[0].reason;
  EXPECT_EQ(cut.revision(), 1U);
  cluster_->resume(0);
  cluster_->resume(1);
  ASSERT_TRUE(cluster_->wait_ready());
  const auto again = cut.commit({submission});
  ASSERT_TRUE(again[0].status == ChangeOutcome::Status::kCommitted ||
              again[0].status == ChangeOutcome::Status::kDuplicate)
      << again[0].reason;
  EXPECT_EQ(again[0].correction_id, 2U);
  auto fresh = open_store();
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->revision(), 2U);
  EXPECT_EQ(fresh->stats().corrections, 2U);
  EXPECT_EQ(fresh->check(), std::vector<std::string>{});
}

// Past the backend quota etcd raises NOSPACE: the submitter is told to retry later
// with the reason, nothing crashes, and once an operator deletes, compacts,
// defragments and disarms, commits go through again. Seen failing with NOSPACE not
// told apart from other refusals (the reason was etcd's bare message).
TEST_F(EtcdFailureTest, NoSpaceIsRetryLaterWithTheReasonAndRecoversAfterCompactionAndDefrag) {
  start(1, 4LL << 20);
  auto store = open_store();
  ASSERT_TRUE(store);
  std::mt19937_64 rng(3);
  ASSERT_EQ(store->commit({add(rng, 5, 1)})[0].status, ChangeOutcome::Status::kCommitted);
  auto& client = store->client();
  const std::string junk(256 << 10, 'x');
  bool full = false;
  for (int i = 0; i < 200 && !full; ++i) {
    auto r =
        client.txn({}, {etcd::Op{etcd::Op::Kind::kPut, "/junk/" + std::to_string(i), junk, {}}});
    full = r.status == etcd::CallStatus::kNoSpace;
  }
  ASSERT_TRUE(full) << "etcd never raised NOSPACE";
  const auto out = store->commit({add(rng, 5, 2)});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kRetryLater);
  EXPECT_NE(out[0].reason.find("retry later: the etcd cluster is out of space"), std::string::npos)
      << out[0].reason;
  EXPECT_FALSE(store->probe_writable().ok());
  EXPECT_EQ(store->revision(), 1U);
  // The operator's recovery.
  auto deleted = client.txn(
      {}, {etcd::Op{etcd::Op::Kind::kDeleteRange, "/junk/", {}, etcd::prefix_end("/junk/")}});
  ASSERT_EQ(deleted.status, etcd::CallStatus::kOk) << deleted.message;
  ASSERT_TRUE(client.compact(deleted.header_revision).ok());
  ASSERT_TRUE(client.defragment_all().ok());
  ASSERT_TRUE(client.disarm_alarms().ok());
  EXPECT_TRUE(store->probe_writable().ok());
  const auto again = store->commit({add(rng, 5, 2)});
  ASSERT_EQ(again[0].status, ChangeOutcome::Status::kCommitted) << again[0].reason;
  EXPECT_EQ(again[0].revision, 2U);
  EXPECT_EQ(store->check(), std::vector<std::string>{});
}

// Our history is keys of our own, never etcd's MVCC history: a gateway (or robot
// catch-up) far behind an etcd compaction still gets every change.
TEST_F(EtcdFailureTest, AReaderBehindACompactedRevisionStillCatchesUp) {
  start(1);
  auto writer = open_store();
  auto behind = open_store();
  ASSERT_TRUE(writer && behind);
  std::mt19937_64 rng(4);
  for (std::uint64_t round = 0; round < 6; ++round) {
    std::vector<ChangeRequest> batch;
    for (std::uint64_t i = 1; i <= 10; ++i) batch.push_back(add(rng, 9, round * 10 + i));
    for (const auto& o : writer->commit(batch))
      ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted);
  }
  ASSERT_EQ(writer
                ->commit({[&] {
                  ChangeRequest r;
                  r.client_id = 1;
                  r.incarnation = 9;
                  r.request_id = 1000;
                  r.op = ChangeOp::kRetract;
                  r.target_id = 5;
                  return r;
                }()})[0]
                .status,
            ChangeOutcome::Status::kCommitted);
  auto& client = writer->client();
  auto now = client.range("/team/head");
  ASSERT_EQ(now.status, etcd::CallStatus::kOk);
  ASSERT_TRUE(client.compact(now.header_revision).ok());
  ASSERT_TRUE(client.defragment_all().ok());
  EXPECT_EQ(behind->revision(), 0U);
  auto moved = behind->refresh();
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_TRUE(moved.value());
  EXPECT_EQ(behind->revision(), 61U);
  EXPECT_EQ(behind->newest_after(0).size(), 60U);
  EXPECT_EQ(behind->live_count(), 59U);
  auto history = behind->history(5);
  ASSERT_TRUE(history.ok());
  EXPECT_EQ(history.value().size(), 2U);
  EXPECT_EQ(behind->check(), std::vector<std::string>{});
}

}  // namespace
}  // namespace cdemo::store

namespace cdemo::store {
namespace {

// Waits (bounded) until `calls` moves past `seen`; the new count.
std::uint64_t wait_for_call(const std::atomic<std::uint64_t>& calls, std::uint64_t seen) {
  test::wait_until([&] { return calls.load() > seen; }, 5s);
  return calls.load();
}

// A gateway follows the others by a watch of the head: another writer's commit calls
// it at once, its own does not. When the revision the watch starts from is compacted
// (a gateway that was away), etcd cancels the watch and the gateway reads what it
// missed from our own log keys. Seen failing with the compacted cancel ignored (the
// watch went on from the compact revision without a call: waited 5 s for nothing).
TEST_F(EtcdFailureTest, AGatewayFollowsByAWatchAndFromOurLogKeysPastACompaction) {
  start(1);
  auto writer = open_store();
  auto follower = open_store();
  ASSERT_TRUE(writer && follower);
  std::atomic<std::uint64_t> calls{0};
  auto count = [&] { calls.fetch_add(1); };
  ASSERT_TRUE(follower->watch_others(count));
  std::mt19937_64 rng(11);
  ASSERT_EQ(writer->commit({add(rng, 12, 1)})[0].status, ChangeOutcome::Status::kCommitted);
  auto seen = wait_for_call(calls, 0);
  ASSERT_GT(seen, 0U) << "the watch did not tell of the other writer's commit";
  ASSERT_TRUE(follower->refresh().ok());
  EXPECT_EQ(follower->revision(), 1U);
  // Its own commit is not news.
  ASSERT_EQ(follower->commit({add(rng, 13, 1)})[0].status, ChangeOutcome::Status::kCommitted);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(calls.load(), seen);
  // Away while the others commit and etcd compacts.
  ASSERT_FALSE(follower->watch_others({}));
  for (std::uint64_t round = 0; round < 5; ++round) {
    std::vector<ChangeRequest> batch;
    for (std::uint64_t i = 1; i <= 10; ++i) batch.push_back(add(rng, 12, 100 + round * 10 + i));
    for (const auto& o : writer->commit(batch)) {
      ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted);
    }
  }
  // Compacted past the last head put (another key written after it, as a probe does):
  // a watch from the compact revision alone would never see the missed commits.
  auto& client = writer->client();
  const auto other = client.txn({}, {etcd::Op{etcd::Op::Kind::kPut, "/other", "x", {}}});
  ASSERT_EQ(other.status, etcd::CallStatus::kOk);
  ASSERT_TRUE(client.compact(other.header_revision).ok());
  seen = calls.load();
  ASSERT_TRUE(follower->watch_others(count));
  EXPECT_GT(wait_for_call(calls, seen), seen) << "a compacted watch was not reported";
  EXPECT_EQ(follower->watch_compactions(), 1U);
  auto moved = follower->refresh();
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_EQ(follower->revision(), 52U);
  EXPECT_EQ(follower->newest_after(2).size(), 50U);
  // And it goes on watching from the compact revision.
  seen = calls.load();
  ASSERT_EQ(writer->commit({add(rng, 12, 999)})[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_GT(wait_for_call(calls, seen), seen);
  ASSERT_TRUE(follower->refresh().ok());
  EXPECT_EQ(follower->revision(), 53U);
  EXPECT_EQ(follower->check(), std::vector<std::string>{});
}

}  // namespace
}  // namespace cdemo::store

namespace cdemo::store {
namespace {

// An import of any size is one change: its 1000 corrections get 1000 contiguous
// revisions, staged in chunks, and a reader following the head all along sees the
// store before the import or after it, never in between. Its request records are
// copied after the head Txn (so a repeat of the import is answered duplicate), and
// nothing staged is left. Seen failing with commit_as_one() as commit() (groups of
// 40 each visible on its own: the reader saw revisions 41, 81, ...).
TEST_F(EtcdFailureTest, AnImportOfAnySizeBecomesVisibleAsOneChange) {
  start(1);
  auto writer = open_store();
  auto reader = open_store();
  ASSERT_TRUE(writer && reader);
  std::mt19937_64 rng(21);
  ASSERT_EQ(writer->commit({add(rng, 22, 1)})[0].status, ChangeOutcome::Status::kCommitted);
  constexpr std::uint64_t kImport = 1000;
  std::vector<ChangeRequest> import;
  for (std::uint64_t i = 1; i <= kImport; ++i) import.push_back(add(rng, 23, i));
  std::set<std::uint64_t> seen;
  std::atomic<bool> done{false};
  std::string failure;
  std::thread follower([&] {
    while (!done.load()) {
      auto moved = reader->refresh();
      if (!moved) failure = moved.error().message;
      seen.insert(reader->revision());
    }
  });
  const auto outcomes = writer->commit_as_one(import);
  test::wait_until([&] { return seen.count(kImport + 1) != 0; }, 10s);
  done = true;
  follower.join();
  EXPECT_EQ(failure, "");
  ASSERT_EQ(outcomes.size(), kImport);
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    ASSERT_EQ(outcomes[i].status, ChangeOutcome::Status::kCommitted) << outcomes[i].reason;
    ASSERT_EQ(outcomes[i].revision, i + 2);
  }
  std::set<std::uint64_t> between;
  for (auto r : seen) {
    if (r != 1 && r != kImport + 1) between.insert(r);
  }
  EXPECT_TRUE(between.empty()) << "the reader saw " << between.size()
                               << " revisions inside the import, the first "
                               << (between.empty() ? 0 : *between.begin());
  EXPECT_EQ(seen.count(kImport + 1), 1U);
  // The request records are in place: the same import again is all duplicates.
  const auto again = writer->commit_as_one(import);
  for (const auto& o : again) ASSERT_EQ(o.status, ChangeOutcome::Status::kDuplicate) << o.reason;
  auto fresh = open_store();
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->revision(), kImport + 1);
  EXPECT_EQ(fresh->stats().requests, kImport + 1);
  const auto staged = writer->client().range("/team/s/", etcd::prefix_end("/team/s/"), 0, true);
  ASSERT_EQ(staged.status, etcd::CallStatus::kOk);
  EXPECT_TRUE(staged.kvs.empty()) << staged.kvs.size() << " staged keys left";
  EXPECT_EQ(fresh->check(), std::vector<std::string>{});
}

}  // namespace
}  // namespace cdemo::store
