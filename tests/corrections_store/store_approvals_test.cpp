// Issue 25: the teacher's approvals in the store as their own kind (docs/store.md,
// "Approvals"). The engine on real SQLite files, the store binary over DDS with a robot's
// live set and decision maker, and the CLI. Approvals never count as corrections.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>

#include <fstream>
#include <random>

#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/store/store.hpp"
#include "store_fixture.hpp"
#include "store_schema_v1.hpp"

namespace cdemo::store_test {
namespace {

using store::ChangeOp;
using store::ChangeOutcome;
using store::ChangeRequest;
using store::CorrectionStore;

constexpr auto kApproval = core::CorrectionKind::kApproval;

// A state where the hand-coded choice is to dribble (a blocked goal slot), nudged by `by`
// in slot 3.
core::ObservedState blocked(const core::DecisionConfig& config, float by = 0.0F) {
  auto s = core::make_open_state(config, 0.0F, 3.0F);
  s.slot_dist[7] = 1.0F;
  s.slot_dist[3] -= by;
  return s;
}

class StoreApprovalsTest : public ::testing::Test {
 protected:
  std::unique_ptr<CorrectionStore> open_store(const std::string& path) {
    store::StoreOptions options;
    options.db_path = path;
    auto opened = CorrectionStore::open(options);
    EXPECT_TRUE(opened.ok()) << (opened.ok() ? "" : opened.error().message);
    return opened.ok() ? std::move(opened).value() : nullptr;
  }
  ChangeRequest add(core::ObservedState state, core::Action action,
                    core::CorrectionKind kind = core::CorrectionKind::kCorrection) {
    ChangeRequest r;
    r.client_id = 7;
    r.request_id = ++request_;
    r.op = ChangeOp::kAdd;
    r.point = core::DecisionPoint::kAction;
    r.state = std::move(state);
    r.choice = core::Choice{action, -1};
    r.kind = kind;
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
    r.choice = core::Choice{core::Action::kDribble, -1};
    return r;
  }
  CommandResult cli(std::vector<std::string> args, const std::string& db) {
    args.insert(args.end(), {"--db", db});
    return run_store_command(dir_, args, "cli" + std::to_string(++runs_));
  }

  test::TempDir dir_;
  core::DecisionConfig config_;
  std::mt19937_64 rng_{25};
  std::uint64_t request_ = 0;
  int runs_ = 0;
};

// Seen failing with record_conflicts counting approvals as corrections (live_count 4,
// and a conflict pair between correction 1 and approval 3).
TEST_F(StoreApprovalsTest, TheEngineKeepsApprovalsApartAndNeverCountsThemAsCorrections) {
  const std::string path = dir_.file("c.db");
  auto db = open_store(path);
  ASSERT_TRUE(db);
  // Approval 3 is of another choice at correction 1's very state: two corrections there
  // would conflict; an approval does not.
  auto out = db->commit({add(blocked(config_), core::Action::kShoot),
                         add(random_state(rng_, config_), core::Action::kDribble),
                         add(blocked(config_), core::Action::kDribble, kApproval),
                         add(random_state(rng_, config_), core::Action::kShoot, kApproval)});
  for (const auto& o : out) ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted) << o.reason;
  EXPECT_TRUE(out[2].conflicts.empty());
  ASSERT_EQ(out[2].versions.size(), 1U);
  EXPECT_EQ(out[2].versions[0].kind, kApproval);
  EXPECT_EQ(db->revision(), 4U);
  EXPECT_EQ(db->live_count(), 2U);
  auto s = db->stats();
  EXPECT_EQ(s.corrections, 2U);
  EXPECT_EQ(s.live, 2U);
  EXPECT_EQ(s.approvals, 2U);
  EXPECT_EQ(s.live_approvals, 2U);
  EXPECT_EQ(s.conflict_pairs, 0U);

  // An approval keeps its choice; it can be retracted, and reverted back.
  out = db->commit({change(ChangeOp::kSupersede, 3)});
  EXPECT_EQ(out[0].status, ChangeOutcome::Status::kRejected);
  EXPECT_NE(out[0].reason.find("approval"), std::string::npos) << out[0].reason;
  out = db->commit({change(ChangeOp::kRetract, 3)});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted) << out[0].reason;
  EXPECT_EQ(out[0].versions[0].kind, kApproval);
  EXPECT_FALSE(out[0].versions[0].live);
  EXPECT_EQ(db->live_count(), 2U);
  EXPECT_EQ(db->stats().live_approvals, 1U);
  out = db->commit({change(ChangeOp::kRevert, 0, 4)});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted) << out[0].reason;
  EXPECT_EQ(db->stats().live_approvals, 2U);
  EXPECT_EQ(db->live_count(), 2U);
  EXPECT_TRUE(db->check().empty());

  // Reopened, everything is read back as it was, kinds included.
  db.reset();
  db = open_store(path);
  ASSERT_TRUE(db);
  EXPECT_EQ(db->live_count(), 2U);
  EXPECT_EQ(db->stats().live_approvals, 2U);
  auto history = db->history(3);
  ASSERT_TRUE(history.ok());
  ASSERT_EQ(history.value().size(), 3U);
  for (const auto& v : history.value()) EXPECT_EQ(v.kind, kApproval);
  auto live = db->live_at();
  ASSERT_TRUE(live.ok());
  ASSERT_EQ(live.value().size(), 4U);
  EXPECT_EQ(live.value()[2].kind, kApproval);
  EXPECT_EQ(live.value()[0].kind, core::CorrectionKind::kCorrection);
  EXPECT_TRUE(db->check().empty());
}

// An id keeps its kind: `check` finds an approval whose older version was turned into a
// correction by hand (the newest version, and so every counter, still agree). Seen
// failing with the kinds query left out of CorrectionStore::check.
TEST_F(StoreApprovalsTest, CheckFindsAnIdWhoseVersionsAreOfTwoKinds) {
  const std::string path = dir_.file("c.db");
  {
    auto db = open_store(path);
    ASSERT_TRUE(db);
    auto out = db->commit({add(random_state(rng_, config_), core::Action::kShoot),
                           add(random_state(rng_, config_), core::Action::kShoot, kApproval)});
    ASSERT_EQ(out[1].status, ChangeOutcome::Status::kCommitted);
    out = db->commit({change(ChangeOp::kRetract, 2)});
    ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted) << out[0].reason;
    EXPECT_TRUE(db->check().empty());
    ASSERT_TRUE(db->checkpoint().ok());
  }
  EXPECT_EQ(cli({"check"}, path).exit_code, 0);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE versions SET kind = 0 WHERE revision = 2", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  const auto r = cli({"check"}, path);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("correction 2: its versions are of more than one kind"), std::string::npos)
      << r.out;
}

// A file of schema 4 (before approvals) opens, is migrated, and then keeps approvals.
// Seen failing with kMigrateV4ToV5 left out of begin_migration ("no such column: kind").
TEST_F(StoreApprovalsTest, ASchema4DatabaseIsMigratedAndThenKeepsApprovals) {
  std::vector<core::Correction> old;
  for (std::uint64_t id = 1; id <= 3; ++id) {
    core::Correction c;
    c.id = id;
    c.state = random_state(rng_, config_);
    c.choice = core::Choice{core::Action::kShoot, -1};
    old.push_back(c);
  }
  const std::string path = dir_.file("v4.db");
  ASSERT_TRUE(write_schema_file(path, old, 4).ok());
  auto db = open_store(path);
  ASSERT_TRUE(db);
  EXPECT_EQ(db->revision(), 3U);
  EXPECT_EQ(db->live_count(), 3U);
  EXPECT_EQ(db->stats().approvals, 0U);
  EXPECT_TRUE(db->check().empty());
  auto out = db->commit({add(random_state(rng_, config_), core::Action::kDribble, kApproval)});
  ASSERT_EQ(out[0].status, ChangeOutcome::Status::kCommitted) << out[0].reason;
  EXPECT_EQ(db->live_count(), 3U);
  EXPECT_EQ(db->stats().live_approvals, 1U);
  db.reset();
  const auto stats = cli({"stats"}, path);
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  EXPECT_NE(stats.out.find("schema version  5"), std::string::npos) << stats.out;
  EXPECT_NE(stats.out.find("approvals       1 (live 1"), std::string::npos) << stats.out;
}

// list, show, stats, export and import: approvals are shown as such, counted apart, and
// come back as approvals from an export. An export written before approvals imports.
// Seen failing with correction_to_json leaving the kind out (the import made 3 live
// corrections).
TEST_F(StoreApprovalsTest, TheCliShowsExportsAndImportsApprovalsAsApprovals) {
  const std::string path = dir_.file("c.db");
  {
    auto db = open_store(path);
    ASSERT_TRUE(db);
    auto out = db->commit({add(random_state(rng_, config_), core::Action::kShoot),
                           add(random_state(rng_, config_), core::Action::kDribble, kApproval),
                           add(random_state(rng_, config_), core::Action::kShoot, kApproval)});
    for (const auto& o : out) ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted) << o.reason;
    ASSERT_TRUE(db->checkpoint().ok());
  }
  auto r = cli({"list"}, path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("revision 3: 1 live corrections, 0 conflicting pairs, 2 live approvals"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("APPROVAL"), std::string::npos) << r.out;
  r = cli({"show", "2"}, path);
  EXPECT_NE(r.out.find("approval 2: 1 versions"), std::string::npos) << r.out;
  r = cli({"stats"}, path);
  EXPECT_NE(r.out.find("corrections     1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("live            1 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("approvals       2 (live 2, retracted 0)"), std::string::npos) << r.out;

  const std::string exported = dir_.file("out.json");
  ASSERT_EQ(cli({"export", exported}, path).exit_code, 0);
  auto file = formats::read_corrections_file(exported, config_);
  ASSERT_TRUE(file.ok()) << file.error().message;
  ASSERT_EQ(file.value().corrections.size(), 3U);
  EXPECT_EQ(file.value().corrections[1].kind, kApproval);

  const std::string copy = dir_.file("copy.db");
  r = cli({"import", exported, "--create"}, copy);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("approval 2"), std::string::npos) << r.out;
  r = cli({"stats"}, copy);
  EXPECT_NE(r.out.find("live            1 "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("approvals       2 (live 2"), std::string::npos) << r.out;
  EXPECT_EQ(cli({"check"}, copy).exit_code, 0);

  // An old export (no "kind" key): every entry a correction.
  std::ofstream(dir_.file("old.json")) << formats::corrections_to_text(
      formats::CorrectionsFile{0, {file.value().corrections[0]}, 0, {}});
  r = cli({"import", dir_.file("old.json"), "--create"}, dir_.file("old.db"));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(cli({"stats"}, dir_.file("old.db")).out.find("approvals       0"), std::string::npos);
}

// Over DDS: a robot submits an approval like a correction, the store serves it to every
// robot (catch-up for a late joiner, the corrections topic afterwards), the robot's
// status count and the live set's size leave it out, and a robot's decision maker with
// the approval veto uses it; a retract reaches the robots too.
// Seen failing with LiveCorrectionSet::apply_locked feeding only the corrections'
// database (approval_count 0, and the decision stayed the correction's).
TEST_F(StoreApprovalsTest, TheStoreServesApprovalsToEveryRobotAndTheirDecidersUseThem) {
  StoreProcess store(dir_, dir_.file("data/c.db"), "store");
  {
    dds::Participant participant(dds_options(), "approvals_test");
    store_client::StoreClient robot(participant, 21, config_);
    ASSERT_TRUE(robot.wait_for_store(10s)) << store.process().stderr_text();
    // Correction 1: shoot where the hand-coded choice dribbles. Approval 2, of the
    // hand-coded dribble, a little further off.
    auto c = robot.add(core::DecisionPoint::kAction, blocked(config_), {core::Action::kShoot, -1},
                       21, "t", 5s);
    ASSERT_TRUE(c.accepted()) << c.reason;
    robot.add_async(core::DecisionPoint::kAction, blocked(config_, 0.5F),
                    {core::Action::kDribble, -1}, 21, "t", kApproval);
    ASSERT_TRUE(robot.wait_idle(10s));

    // A robot that joins now catches both up; only one is a correction.
    store_client::LiveCorrectionSet live(participant, 22, config_, "");
    ASSERT_TRUE(live.wait_for_revision(2, 10s)) << live.revision();
    EXPECT_EQ(live.size(), 1U);
    EXPECT_EQ(live.approval_count(), 1U);
    EXPECT_EQ(live.snapshot().size(), 1U);
    ASSERT_TRUE(test::wait_until([&] { return live.store_status().revision() == 2; }, 5s));
    EXPECT_EQ(live.store_status().live_count(), 1U);

    // The paper's rule replays the correction; the veto keeps the hand-coded choice at a
    // state as close to the approval as to the correction.
    std::shared_ptr<const core::CorrectionLookup> lookup(&live, [](auto*) {});
    std::shared_ptr<const core::ApprovalLookup> approvals(&live.approvals(), [](auto*) {});
    behavior::CorrectedDecisionMaker paper(config_, lookup);
    behavior::CorrectedDecisionMaker veto(config_, lookup, approvals);
    behavior::DecisionContext context;
    context.state = blocked(config_, 0.25F);
    EXPECT_EQ(paper.decide(context).source, core::DecisionSource::kCorrection);
    const auto vetoed = veto.decide(context);
    EXPECT_EQ(vetoed.source, core::DecisionSource::kHandCoded) << vetoed.reason;
    EXPECT_NE(vetoed.reason.find("approval 2"), std::string::npos) << vetoed.reason;

    // A retract of the approval reaches the robot on the corrections topic.
    store_client::ClientOptions teacher_options;
    teacher_options.teacher_commands = true;
    store_client::StoreClient teacher(participant, 23, config_, teacher_options);
    ASSERT_TRUE(teacher.wait_for_store(10s));
    const auto retracted = teacher.retract(2, "t", 5s);
    ASSERT_TRUE(retracted.accepted()) << retracted.reason;
    ASSERT_TRUE(live.wait_for_revision(3, 10s));
    EXPECT_EQ(live.approval_count(), 0U);
    EXPECT_EQ(veto.decide(context).source, core::DecisionSource::kCorrection);
  }
  EXPECT_EQ(store.process().stop(SIGTERM, 5s), 0) << store.process().stderr_text();
}

}  // namespace
}  // namespace cdemo::store_test
