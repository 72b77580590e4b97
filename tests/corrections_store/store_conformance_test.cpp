// The storage-engine conformance suite: the same tests against the SQLite file and a
// real etcd (Debian's etcd-server, one member on free loopback ports, its data in a
// temporary folder). Without etcd the etcd half skips with the reason.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "cdemo/store/store.hpp"
#include "store_fixture.hpp"
#ifdef CDEMO_HAVE_ETCD
#include "cdemo/store/etcd_store.hpp"
#include "etcd_fixture.hpp"
#endif

namespace cdemo::store {
namespace {

using store_test::random_state;
using namespace std::chrono_literals;

#ifdef CDEMO_HAVE_ETCD
// One etcd member for the whole suite; each test has its own key prefix.
struct SharedEtcd {
  test::TempDir dir;
  std::unique_ptr<etcd_test::EtcdCluster> cluster;
  std::string failure;
};
SharedEtcd*& shared_etcd_slot() {
  static SharedEtcd* slot = nullptr;
  return slot;
}
SharedEtcd* shared_etcd_ptr() { return shared_etcd_slot(); }
SharedEtcd& shared_etcd() {
  static SharedEtcd* shared = [] {
    auto* s = new SharedEtcd;  // lives to the end of the process; the atexit below stops it
    if (auto why = etcd_test::etcd_unavailable()) {
      s->failure = *why;
      return s;
    }
    s->cluster =
        std::make_unique<etcd_test::EtcdCluster>(s->dir, etcd_test::EtcdCluster::Options{});
    if (!s->cluster->wait_ready()) s->failure = "etcd did not become ready within 30 s";
    shared_etcd_slot() = s;
    std::atexit([] { delete shared_etcd_ptr(); });
    return s;
  }();
  return *shared;
}
#endif

class EngineConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    static int counter = 0;
    prefix_ = "/cdemo-test-" + std::to_string(getpid()) + "-" + std::to_string(++counter) + "/";
    if (GetParam() == "etcd") {
#ifdef CDEMO_HAVE_ETCD
      if (!shared_etcd().failure.empty()) GTEST_SKIP() << shared_etcd().failure;
#else
      GTEST_SKIP() << "built without the etcd engine (gRPC or etcd's protos missing)";
#endif
    }
  }
  std::unique_ptr<StorageEngine> open_store() {
    if (GetParam() == "sqlite") {
      StoreOptions options;
      options.db_path = dir_.file("c.db");
      auto opened = CorrectionStore::open(options);
      EXPECT_TRUE(opened.ok()) << (opened.ok() ? "" : opened.error().message);
      return opened.ok() ? std::unique_ptr<StorageEngine>(std::move(opened).value()) : nullptr;
    }
#ifdef CDEMO_HAVE_ETCD
    EtcdStoreOptions options;
    options.client.endpoints = shared_etcd().cluster->endpoints();
    options.prefix = prefix_;
    auto opened = EtcdStore::open(options);
    EXPECT_TRUE(opened.ok()) << (opened.ok() ? "" : opened.error().message);
    return opened.ok() ? std::unique_ptr<StorageEngine>(std::move(opened).value()) : nullptr;
#else
    return nullptr;
#endif
  }
  ChangeRequest add(core::ObservedState state, core::Action action, std::uint64_t incarnation = 0) {
    ChangeRequest r;
    r.client_id = 7;
    r.request_id = ++request_;
    r.incarnation = incarnation;
    r.op = ChangeOp::kAdd;
    r.point = core::DecisionPoint::kAction;
    r.state = std::move(state);
    r.choice = core::Choice{action, -1};
    r.teacher = "t";
    r.author_robot = 3;
    return r;
  }
  ChangeRequest change(ChangeOp op, std::uint64_t target, std::uint64_t target_revision = 0) {
    ChangeRequest r;
    r.client_id = 7;
    r.request_id = ++request_;
    r.op = op;
    r.target_id = target;
    r.target_revision = target_revision;
    r.choice = core::Choice{core::Action::kShoot, -1};
    return r;
  }

  test::TempDir dir_;
  std::string prefix_;
  core::DecisionConfig config_;
  std::mt19937_64 rng_{42};
  std::uint64_t request_ = 0;
};

TEST_P(EngineConformance, EveryChangeGetsTheNextRevisionAndKeepsItsHistory) {
  auto db = open_store();
  ASSERT_TRUE(db);
  std::vector<ChangeRequest> batch;
  for (int i = 0; i < 5; ++i)
    batch.push_back(add(random_state(rng_, config_), core::Action::kDribble));
  auto outcomes = db->commit(batch);
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    ASSERT_EQ(outcomes[i].status, ChangeOutcome::Status::kCommitted) << outcomes[i].reason;
    EXPECT_EQ(outcomes[i].revision, i + 1);
    EXPECT_EQ(outcomes[i].correction_id, i + 1);
  }
  auto sup = db->commit({change(ChangeOp::kSupersede, 2)});
  ASSERT_EQ(sup[0].status, ChangeOutcome::Status::kCommitted) << sup[0].reason;
  EXPECT_EQ(sup[0].revision, 6U);
  auto ret = db->commit({change(ChangeOp::kRetract, 3)});
  ASSERT_EQ(ret[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_EQ(ret[0].revision, 7U);
  EXPECT_EQ(db->live_count(), 4U);
  auto history = db->history(2);
  ASSERT_TRUE(history.ok()) << history.error().message;
  ASSERT_EQ(history.value().size(), 2U);
  EXPECT_EQ(history.value()[0].choice.action, core::Action::kDribble);
  EXPECT_EQ(history.value()[1].choice.action, core::Action::kShoot);
  auto at5 = db->live_at(5);
  ASSERT_TRUE(at5.ok());
  EXPECT_EQ(at5.value().size(), 5U);
  auto diff = db->diff(5, 7);
  ASSERT_TRUE(diff.ok());
  ASSERT_EQ(diff.value().size(), 2U);
  EXPECT_EQ(diff.value()[0].id, 2U);
  EXPECT_FALSE(diff.value()[1].after.has_value());
  auto rev = db->commit({change(ChangeOp::kRevert, 0, 5)});
  ASSERT_EQ(rev[0].status, ChangeOutcome::Status::kCommitted) << rev[0].reason;
  EXPECT_EQ(rev[0].revision, 9U);
  EXPECT_EQ(rev[0].versions.size(), 2U);
  EXPECT_EQ(db->live_count(), 5U);
  EXPECT_EQ(db->history(2).value().size(), 3U);
  EXPECT_EQ(db->check(), std::vector<std::string>{});
  const auto stats_before = db->stats();
  db.reset();
  auto again = open_store();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->revision(), 9U);
  EXPECT_EQ(again->live_count(), 5U);
  EXPECT_EQ(again->newest_after(7).size(), 2U);
  EXPECT_EQ(again->stats().requests, stats_before.requests);
  EXPECT_EQ(again->stats().corrections, 5U);
  EXPECT_EQ(again->stats().store_uuid, stats_before.store_uuid);
}

TEST_P(EngineConformance, ARepeatedRequestGetsTheOriginalAnswerEvenAfterAReopen) {
  auto db = open_store();
  ASSERT_TRUE(db);
  const auto first = add(random_state(rng_, config_), core::Action::kShoot, 99);
  auto out = db->commit({first, first});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_EQ(out[1].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(out[1].correction_id, out[0].correction_id);
  auto repeated = db->commit({first});
  EXPECT_EQ(repeated[0].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(repeated[0].revision, out[0].revision);
  db.reset();
  auto again = open_store();
  ASSERT_TRUE(again);
  auto later = again->commit({first});
  EXPECT_EQ(later[0].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(later[0].correction_id, out[0].correction_id);
  EXPECT_EQ(again->revision(), 1U);
  EXPECT_EQ(again->stats().requests, 1U);
  EXPECT_EQ(again->check(), std::vector<std::string>{});
}

TEST_P(EngineConformance, InvalidSubmissionsAreRejectedWithTheReasonAndNothingIsStored) {
  auto db = open_store();
  ASSERT_TRUE(db);
  auto bad_slot = add(random_state(rng_, config_), core::Action::kShoot);
  bad_slot.state.slot_dist.pop_back();
  auto no_target = change(ChangeOp::kRetract, 42);
  auto future = change(ChangeOp::kRevert, 0, 10);
  auto out = db->commit({bad_slot, no_target, future});
  for (const auto& o : out) EXPECT_EQ(o.status, ChangeOutcome::Status::kRejected);
  EXPECT_NE(out[0].reason.find("state"), std::string::npos) << out[0].reason;
  EXPECT_NE(out[1].reason.find("no correction 42"), std::string::npos) << out[1].reason;
  EXPECT_NE(out[2].reason.find("after the current revision"), std::string::npos);
  EXPECT_EQ(db->revision(), 0U);
  EXPECT_EQ(db->check(), std::vector<std::string>{});
}

TEST_P(EngineConformance, ConflictsWithinAndAcrossBatchesMatchAPlainScanOfTheLiveSet) {
  auto db = open_store();
  ASSERT_TRUE(db);
  // Few distinct states, both actions: many conflicts, within and across batches.
  std::vector<core::ObservedState> states;
  for (int i = 0; i < 6; ++i) states.push_back(random_state(rng_, config_));
  std::uniform_int_distribution<int> pick(0, 5);
  for (int round = 0; round < 6; ++round) {
    std::vector<ChangeRequest> batch;
    for (int i = 0; i < 7; ++i) {
      batch.push_back(add(states[static_cast<std::size_t>(pick(rng_))],
                          pick(rng_) % 2 == 0 ? core::Action::kShoot : core::Action::kDribble));
    }
    if (round > 1) batch.push_back(change(ChangeOp::kRetract, static_cast<std::uint64_t>(round)));
    if (round > 2)
      batch.push_back(change(ChangeOp::kSupersede, static_cast<std::uint64_t>(round + 5)));
    (void)db->commit(batch);
  }
  auto live = db->live_at();
  ASSERT_TRUE(live.ok());
  auto recorded = db->live_conflict_pairs();
  ASSERT_TRUE(recorded.ok());
  EXPECT_EQ(recorded.value(), db->conflict_pairs(live.value()));
  EXPECT_GT(recorded.value().size(), 0U);
  EXPECT_EQ(db->stats().conflict_pairs, recorded.value().size());
  EXPECT_EQ(db->check(), std::vector<std::string>{});
}

// 300 retractions in one revert: more than one etcd Txn holds (128 operations), so
// the etcd engine stages it in chunks and shows it in one head Txn.
TEST_P(EngineConformance, ARevertOfAnySizeIsOneChange) {
  auto db = open_store();
  ASSERT_TRUE(db);
  for (int round = 0; round < 10; ++round) {
    std::vector<ChangeRequest> batch;
    for (int i = 0; i < 30; ++i)
      batch.push_back(add(random_state(rng_, config_), core::Action::kShoot));
    for (const auto& o : db->commit(batch))
      ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted) << o.reason;
  }
  ASSERT_EQ(db->revision(), 300U);
  auto out = db->commit({change(ChangeOp::kRevert, 0, 0)});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted) << out[0].reason;
  EXPECT_EQ(out[0].versions.size(), 300U);
  EXPECT_EQ(out[0].revision, 600U);
  EXPECT_EQ(db->live_count(), 0U);
  EXPECT_EQ(db->check(), std::vector<std::string>{});
  db.reset();
  auto again = open_store();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->revision(), 600U);
  EXPECT_EQ(again->live_count(), 0U);
  EXPECT_EQ(again->newest_after(0).size(), 300U);
  auto back = again->commit({change(ChangeOp::kRevert, 0, 300)});
  ASSERT_EQ(back[0].status, ChangeOutcome::Status::kCommitted) << back[0].reason;
  EXPECT_EQ(again->live_count(), 300U);
  EXPECT_EQ(again->check(), std::vector<std::string>{});
}

TEST_P(EngineConformance, EachVersionAndRequestListEverythingInRevisionOrder) {
  auto db = open_store();
  ASSERT_TRUE(db);
  (void)db->commit({add(random_state(rng_, config_), core::Action::kShoot, 5),
                    add(random_state(rng_, config_), core::Action::kDribble, 5)});
  (void)db->commit({change(ChangeOp::kRetract, 1)});
  std::vector<std::uint64_t> revisions;
  std::vector<ChangeOp> ops;
  db->each_version(0, [&](const StoredVersion& v) {
    revisions.push_back(v.correction.revision);
    ops.push_back(v.op);
  });
  EXPECT_EQ(revisions, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(ops, (std::vector<ChangeOp>{ChangeOp::kAdd, ChangeOp::kAdd, ChangeOp::kRetract}));
  std::vector<std::uint64_t> requests;
  db->each_request([&](const StoredRequest& r) { requests.push_back(r.revision); });
  EXPECT_EQ(requests, (std::vector<std::uint64_t>{1, 2, 3}));
}

INSTANTIATE_TEST_SUITE_P(Engines, EngineConformance, ::testing::Values("sqlite", "etcd"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace cdemo::store
