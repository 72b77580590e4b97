// The versioned store on real SQLite files, without DDS.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <map>
#include <random>

#include "cdemo/core/free_space.hpp"
#include "cdemo/store/store.hpp"
#include "store_fixture.hpp"
#include "store_schema_v1.hpp"

namespace cdemo::store {
namespace {

using store_test::random_state;

class StoreEngineTest : public ::testing::Test {
 protected:
  std::unique_ptr<CorrectionStore> open_store() {
    StoreOptions options;
    options.db_path = dir_.file("c.db");
    auto opened = CorrectionStore::open(options);
    EXPECT_TRUE(opened.ok()) << (opened.ok() ? "" : opened.error().message);
    return opened.ok() ? std::move(opened).value() : nullptr;
  }
  ChangeRequest add(core::ObservedState state, core::Action action) {
    ChangeRequest r;
    r.client_id = 7;
    r.request_id = ++request_;
    r.op = ChangeOp::kAdd;
    r.point = core::DecisionPoint::kAction;
    r.state = std::move(state);
    r.choice = core::Choice{action, -1};
    r.teacher = "t";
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
  core::DecisionConfig config_;
  std::mt19937_64 rng_{42};
  std::uint64_t request_ = 0;
};

TEST_F(StoreEngineTest, EveryChangeGetsTheNextRevisionAndKeepsItsHistory) {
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
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history.value().size(), 2U);
  EXPECT_EQ(history.value()[0].choice.action, core::Action::kDribble);
  EXPECT_EQ(history.value()[1].choice.action, core::Action::kShoot);
  EXPECT_EQ(history.value()[1].version, 2U);

  auto at5 = db->live_at(5);
  ASSERT_TRUE(at5.ok());
  EXPECT_EQ(at5.value().size(), 5U);
  EXPECT_EQ(at5.value()[1].choice.action, core::Action::kDribble);
  auto diff = db->diff(5, 7);
  ASSERT_TRUE(diff.ok());
  ASSERT_EQ(diff.value().size(), 2U);
  EXPECT_EQ(diff.value()[0].id, 2U);
  EXPECT_FALSE(diff.value()[1].after.has_value());

  // Revert to 5: correction 2 back to dribble, 3 live again, as two new revisions.
  ChangeRequest revert = change(ChangeOp::kRevert, 0, 5);
  auto rev = db->commit({revert});
  ASSERT_EQ(rev[0].status, ChangeOutcome::Status::kCommitted) << rev[0].reason;
  EXPECT_EQ(rev[0].revision, 9U);
  EXPECT_EQ(rev[0].versions.size(), 2U);
  auto now = db->live_at();
  ASSERT_TRUE(now.ok());
  EXPECT_EQ(now.value().size(), 5U);
  EXPECT_EQ(now.value()[1].choice.action, core::Action::kDribble);
  EXPECT_EQ(db->history(2).value().size(), 3U);
  EXPECT_TRUE(db->check().empty());

  // All of it survives a reopen.
  db.reset();
  auto again = open_store();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->revision(), 9U);
  EXPECT_EQ(again->live_count(), 5U);
  EXPECT_EQ(again->newest_after(7).size(), 2U);
}

TEST_F(StoreEngineTest, InvalidSubmissionsAreRejectedWithTheReasonAndNothingIsStored) {
  auto db = open_store();
  ASSERT_TRUE(db);
  auto good = add(random_state(rng_, config_), core::Action::kShoot);
  std::vector<std::pair<ChangeRequest, std::string>> cases;
  auto r = good;
  r.state.slot_dist.pop_back();
  cases.emplace_back(r, "slot");
  r = good;
  r.state.slot_dist[3] = std::nanf("");
  cases.emplace_back(r, "slot_dist[3]");
  r = good;
  r.state.slot_dist[4] = -0.5F;
  cases.emplace_back(r, "slot_dist[4]");
  r = good;
  r.state.slot_dist[5] = 99.0F;
  cases.emplace_back(r, "slot_dist[5]");
  r = good;
  r.point = static_cast<core::DecisionPoint>(9);
  cases.emplace_back(r, "point");
  r = good;
  r.point = core::DecisionPoint::kDribbleDirection;
  r.choice.slot = 15;
  cases.emplace_back(r, "choice.slot");
  r = good;
  r.teacher = std::string(65, 'x');
  cases.emplace_back(r, "teacher_id");
  cases.emplace_back(change(ChangeOp::kSupersede, 77), "no correction 77");
  cases.emplace_back(change(ChangeOp::kRevert, 0, 5), "target_revision");
  for (auto& [request, reason] : cases) {
    request.request_id = ++request_;
    const auto out = db->commit({request});
    ASSERT_EQ(out[0].status, ChangeOutcome::Status::kRejected) << reason;
    EXPECT_NE(out[0].reason.find(reason), std::string::npos) << out[0].reason;
  }
  EXPECT_EQ(db->revision(), 0U);
  EXPECT_EQ(db->stats().requests, 0U);
}

TEST_F(StoreEngineTest, ARepeatedRequestGetsTheOriginalAnswerEvenAfterAReopen) {
  auto db = open_store();
  ASSERT_TRUE(db);
  const auto request = add(random_state(rng_, config_), core::Action::kShoot);
  // Twice in one batch, then again in a later batch.
  auto first = db->commit({request, request});
  EXPECT_EQ(first[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_EQ(first[1].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(first[1].revision, first[0].revision);
  db.reset();
  db = open_store();
  ASSERT_TRUE(db);
  auto again = db->commit({request});
  EXPECT_EQ(again[0].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(again[0].revision, 1U);
  EXPECT_EQ(again[0].correction_id, 1U);
  EXPECT_EQ(db->revision(), 1U);
  EXPECT_EQ(db->live_count(), 1U);
}

TEST_F(StoreEngineTest, ASimilarCorrectionWithAnotherActionIsCommittedAndReportedAsConflicting) {
  auto db = open_store();
  ASSERT_TRUE(db);
  const auto state = random_state(rng_, config_);
  auto near = state;
  near.slot_dist[0] = std::max(0.0F, near.slot_dist[0] - 0.05F);
  auto out = db->commit(
      {add(state, core::Action::kShoot), add(random_state(rng_, config_), core::Action::kShoot)});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_TRUE(out[0].conflicts.empty());
  // Same action: no conflict; another action: a conflict, committed all the same.
  auto same = db->commit({add(near, core::Action::kShoot)});
  EXPECT_TRUE(same[0].conflicts.empty());
  auto other = db->commit({add(near, core::Action::kDribble)});
  ASSERT_EQ(other[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_EQ(other[0].conflicts, (std::vector<std::uint64_t>{1, 3}));
  const auto pairs = db->conflict_pairs(db->live_at().value());
  EXPECT_EQ(pairs.size(), 2U);
  // Within one batch too.
  const auto fresh = random_state(rng_, config_);
  auto batch = db->commit({add(fresh, core::Action::kShoot), add(fresh, core::Action::kDribble)});
  EXPECT_EQ(batch[1].conflicts, (std::vector<std::uint64_t>{batch[0].correction_id}));
}

// The conflict index follows each batch as it is written (so a change is checked
// against the earlier ones of its batch); a transaction that fails must leave it as it
// was. A trigger added from outside makes the batch fail after its retraction.
TEST_F(StoreEngineTest, AFailedTransactionLeavesTheConflictCheckAsItWas) {
  auto db = open_store();
  ASSERT_TRUE(db);
  const auto state = random_state(rng_, config_);
  ASSERT_EQ(db->commit({add(state, core::Action::kShoot)})[0].correction_id, 1U);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(dir_.file("c.db").c_str(), &raw, SQLITE_OPEN_READWRITE, nullptr),
            SQLITE_OK);
  auto exec = [raw](const char* sql) {
    EXPECT_EQ(sqlite3_exec(raw, sql, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(raw);
  };
  exec(
      "CREATE TRIGGER injected_failure BEFORE INSERT ON versions WHEN NEW.teacher = 'boom' "
      "BEGIN SELECT RAISE(ABORT, 'injected failure'); END");
  auto boom = add(random_state(rng_, config_), core::Action::kDribble);
  boom.teacher = "boom";
  const auto failed = db->commit({change(ChangeOp::kRetract, 1), boom});
  for (const auto& out : failed) EXPECT_EQ(out.status, ChangeOutcome::Status::kRetryLater);
  exec("DROP TRIGGER injected_failure");
  sqlite3_close(raw);

  // Correction 1 is still live, so a dribble at its state conflicts with it.
  const auto after = db->commit({add(state, core::Action::kDribble)});
  ASSERT_EQ(after[0].status, ChangeOutcome::Status::kCommitted) << after[0].reason;
  EXPECT_EQ(after[0].conflicts, (std::vector<std::uint64_t>{1}));
  EXPECT_TRUE(db->check().empty());
}

// Batches of adds, supersedes and retractions around a few centres (so that conflicts
// are common), some touching a correction twice in one batch: every answer's conflicts
// are those of a plain similarity scan over the live set just before that change.
TEST_F(StoreEngineTest, ConflictsWithinAndAcrossBatchesMatchAPlainScanOfTheLiveSet) {
  auto db = open_store();
  ASSERT_TRUE(db);
  core::StateSimilarity similarity(config_);
  std::vector<core::ObservedState> centres;
  for (int i = 0; i < 4; ++i) centres.push_back(random_state(rng_, config_));
  std::uniform_real_distribution<float> jitter(-0.1F, 0.1F);
  std::map<std::uint64_t, core::Correction> live;  // the model
  std::uint64_t next_id = 1;
  int conflicts_seen = 0;
  for (int round = 0; round < 60; ++round) {
    auto model = live;
    std::vector<ChangeRequest> batch;
    std::vector<std::vector<std::uint64_t>> expected;
    const int size = 1 + static_cast<int>(rng_() % 12);
    for (int k = 0; k < size; ++k) {
      const auto op = rng_() % 4;
      core::Correction c;
      if (op >= 2 || model.empty()) {
        c.id = next_id++;
        c.point = core::DecisionPoint::kAction;
        c.state = centres[rng_() % centres.size()];
        for (auto& d : c.state.slot_dist) d = std::clamp(d + jitter(rng_), 0.0F, 4.0F);
        c.choice =
            core::Choice{rng_() % 2 == 0 ? core::Action::kShoot : core::Action::kDribble, -1};
        batch.push_back(add(c.state, c.choice.action));
      } else {
        auto it = std::next(model.begin(), static_cast<long>(rng_() % model.size()));
        c = it->second;
        if (op == 0) {
          batch.push_back(change(ChangeOp::kRetract, c.id));
          model.erase(it);
          expected.emplace_back();
          continue;
        }
        c.choice.action =
            c.choice.action == core::Action::kShoot ? core::Action::kDribble : core::Action::kShoot;
        auto r = change(ChangeOp::kSupersede, c.id);
        r.choice = c.choice;
        batch.push_back(r);
      }
      std::vector<std::uint64_t> want;
      for (const auto& [id, other] : model) {
        if (id != c.id && !(other.choice == c.choice) &&
            similarity.similarity(c.state, other.state) > config_.tau) {
          want.push_back(id);
        }
      }
      conflicts_seen += static_cast<int>(want.size());
      expected.push_back(want);
      model[c.id] = c;
    }
    const auto outcomes = db->commit(batch);
    ASSERT_EQ(outcomes.size(), expected.size());
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
      ASSERT_EQ(outcomes[i].status, ChangeOutcome::Status::kCommitted) << outcomes[i].reason;
      EXPECT_EQ(outcomes[i].conflicts, expected[i]) << "round " << round << ", change " << i;
    }
    live = std::move(model);
  }
  EXPECT_GT(conflicts_seen, 100);
  EXPECT_EQ(db->live_count(), live.size());
  EXPECT_TRUE(db->check().empty());
}

TEST_F(StoreEngineTest, ConflictIndexAgreesWithThePlainSimilarity) {
  ConflictIndex index(config_);
  core::StateSimilarity similarity(config_);
  std::vector<core::Correction> stored;
  std::uniform_real_distribution<float> jitter(-0.12F, 0.12F);
  const auto base = random_state(rng_, config_);
  for (std::uint64_t id = 1; id <= 400; ++id) {
    core::Correction c;
    c.id = id;
    c.state = id % 2 == 0 ? random_state(rng_, config_) : base;
    c.state.goal_angle = std::uniform_real_distribution<float>(-2.0F, 2.0F)(rng_);
    for (auto& d : c.state.slot_dist) d = std::clamp(d + jitter(rng_), 0.0F, 4.0F);
    c.choice = core::Choice{id % 3 == 0 ? core::Action::kShoot : core::Action::kDribble, -1};
    index.upsert(c);
    stored.push_back(c);
  }
  int found = 0;
  for (int q = 0; q < 50; ++q) {
    auto query = base;
    query.goal_angle = std::uniform_real_distribution<float>(-2.0F, 2.0F)(rng_);
    const core::Choice choice{core::Action::kShoot, -1};
    std::vector<std::uint64_t> expected;
    for (const auto& c : stored) {
      if (!(c.choice == choice) && similarity.similarity(query, c.state) > config_.tau) {
        expected.push_back(c.id);
      }
    }
    EXPECT_EQ(index.conflicts(core::DecisionPoint::kAction, query, choice), expected);
    found += static_cast<int>(expected.size());
  }
  EXPECT_GT(found, 0);  // the check saw conflicts, not only their absence
}

TEST_F(StoreEngineTest, AnOlderSchemaIsMigrated) {
  std::vector<core::Correction> old;
  for (std::uint64_t id = 1; id <= 3; ++id) {
    core::Correction c;
    c.id = id;
    c.state = random_state(rng_, config_);
    c.choice = core::Choice{core::Action::kShoot, -1};
    old.push_back(c);
  }
  ASSERT_TRUE(store_test::write_schema_v1_file(dir_.file("c.db"), old).ok());
  auto db = open_store();
  ASSERT_TRUE(db);
  EXPECT_EQ(db->revision(), 3U);
  EXPECT_EQ(db->live_count(), 3U);
  EXPECT_TRUE(db->check().empty());
  auto out = db->commit({add(random_state(rng_, config_), core::Action::kDribble)});
  EXPECT_EQ(out[0].status, ChangeOutcome::Status::kCommitted);
  EXPECT_EQ(out[0].revision, 4U);
}

// Schema 3: the idempotence key is (incarnation, request_id); client_id is only the
// reply address (docs/topics.md, "Identities").
TEST_F(StoreEngineTest, RequestsAreKnownByIncarnationAndRequestIdNotByClientId) {
  auto db = open_store();
  ASSERT_TRUE(db);
  auto first = add(random_state(rng_, config_), core::Action::kShoot);
  first.incarnation = 0x1111;
  first.request_id = 1;
  // Another life of a client: the same counter value, another incarnation.
  auto second = add(random_state(rng_, config_), core::Action::kShoot);
  second.incarnation = 0x2222;
  second.request_id = 1;
  auto out = db->commit({first, second});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted) << out[0].reason;
  ASSERT_EQ(out[1].status, ChangeOutcome::Status::kCommitted) << out[1].reason;
  // A robot's outbox resubmits after a restart from another reply address.
  auto again = first;
  again.client_id = 99;
  db.reset();
  db = open_store();
  ASSERT_TRUE(db);
  auto repeat = db->commit({again});
  EXPECT_EQ(repeat[0].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(repeat[0].revision, out[0].revision);
  EXPECT_EQ(db->revision(), 2U);
  EXPECT_TRUE(db->check().empty());
}

TEST_F(StoreEngineTest, ASchema2FileIsMigratedAndItsRequestsStillAnswerDuplicate) {
  std::vector<core::Correction> old;
  for (std::uint64_t id = 1; id <= 2; ++id) {
    core::Correction c;
    c.id = id;
    c.state = random_state(rng_, config_);
    c.choice = core::Choice{core::Action::kShoot, -1};
    old.push_back(c);
  }
  // The helper commits them as client 1, requests 1 and 2, without an incarnation.
  ASSERT_TRUE(store_test::write_schema_file(dir_.file("c.db"), old, 2).ok());
  auto db = open_store();
  ASSERT_TRUE(db);
  EXPECT_EQ(db->stats().schema_version, kSchemaVersion);
  const auto uuid = db->store_uuid();
  EXPECT_NE(uuid, 0U);  // drawn by the migration
  auto repeat = add(random_state(rng_, config_), core::Action::kShoot);
  repeat.client_id = 1;
  repeat.request_id = 2;
  auto out = db->commit({repeat});
  EXPECT_EQ(out[0].status, ChangeOutcome::Status::kDuplicate);
  EXPECT_EQ(out[0].revision, 2U);
  EXPECT_TRUE(db->check().empty());
  db.reset();
  db = open_store();
  ASSERT_TRUE(db);
  EXPECT_EQ(db->store_uuid(), uuid);  // kept in meta, not drawn again
}

TEST_F(StoreEngineTest, EveryNewDatabaseHasItsOwnStoreUuid) {
  auto a = open_store();
  ASSERT_TRUE(a);
  StoreOptions other;
  other.db_path = dir_.file("other.db");
  auto b = CorrectionStore::open(other);
  ASSERT_TRUE(b.ok());
  EXPECT_NE(a->store_uuid(), 0U);
  EXPECT_NE(a->store_uuid(), b.value()->store_uuid());
}

}  // namespace
}  // namespace cdemo::store
