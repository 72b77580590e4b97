// The people's subcommands of corrections_store, on the file and through the store,
// and how the store treats files that are not its own.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "cdemo/formats/json_formats.hpp"
#include "cdemo/store/store.hpp"
#include "store_fixture.hpp"
#include "store_schema_v1.hpp"

namespace cdemo::store_test {
namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class StoreCliTest : public ::testing::Test {
 protected:
  CommandResult cli(std::vector<std::string> args) {
    args.push_back("--db");
    args.push_back(db_);
    return run_store_command(dir_, args, "cli" + std::to_string(++runs_));
  }
  formats::CorrectionsFile sample_file(int count) {
    formats::CorrectionsFile file;
    for (int i = 1; i <= count; ++i) {
      core::Correction c;
      c.id = static_cast<std::uint64_t>(i);
      c.point = i % 2 == 0 ? core::DecisionPoint::kAction : core::DecisionPoint::kDribbleDirection;
      c.state = random_state(rng_, config_);
      c.choice = c.point == core::DecisionPoint::kAction
                     ? core::Choice{core::Action::kShoot, -1}
                     : core::Choice{core::Action::kDribble, i % 15};
      c.teacher = "t" + std::to_string(i);
      file.corrections.push_back(c);
    }
    return file;
  }
  // Starts the store on `path`, expecting it to refuse and exit.
  void expect_refused(const std::string& path, const std::string& message) {
    const std::string before = read_bytes(path);
    StoreProcess store(dir_, path, "refused" + std::to_string(++runs_));
    const int code = store.process().wait(20s);
    EXPECT_EQ(code, 1) << store.process().stderr_text();
    EXPECT_NE(store.process().stderr_text().find(message), std::string::npos)
        << store.process().stderr_text();
    EXPECT_EQ(read_bytes(path), before) << path << " was changed";
  }

  test::TempDir dir_;
  std::string db_ = dir_.file("c.db");
  core::DecisionConfig config_;
  std::mt19937_64 rng_{3};
  int runs_ = 0;
};

TEST_F(StoreCliTest, ImportExportRevertAndAsOfListRoundTripOnTheFile) {
  const auto file = sample_file(6);
  const std::string in = dir_.file("in.json");
  ASSERT_TRUE(formats::write_corrections_file(in, file).ok());
  auto r = cli({"import", in, "--create"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  r = cli({"retract", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("revision 7"), std::string::npos) << r.out;

  r = cli({"list", "--as-of", "6"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("revision 6: 6 live"), std::string::npos) << r.out;
  r = cli({"list"});
  EXPECT_NE(r.out.find("revision 7: 5 live"), std::string::npos) << r.out;
  r = cli({"diff", "6", "7"});
  EXPECT_NE(r.out.find("1 changed"), std::string::npos) << r.out;
  r = cli({"show", "2"});
  EXPECT_NE(r.out.find("2 versions"), std::string::npos) << r.out;

  // Revert to 6, as a new revision; history is kept.
  r = cli({"revert", "6"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("revision 8"), std::string::npos) << r.out;
  r = cli({"show", "2"});
  EXPECT_NE(r.out.find("3 versions"), std::string::npos) << r.out;

  const std::string out = dir_.file("out.json");
  r = cli({"export", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto exported = formats::read_corrections_file(out, config_);
  ASSERT_TRUE(exported.ok()) << exported.error().message;
  EXPECT_EQ(exported.value().revision, 8U);
  ASSERT_EQ(exported.value().corrections.size(), file.corrections.size());
  for (std::size_t i = 0; i < file.corrections.size(); ++i) {
    EXPECT_EQ(exported.value().corrections[i].state.slot_dist, file.corrections[i].state.slot_dist);
    EXPECT_EQ(exported.value().corrections[i].choice, file.corrections[i].choice);
    // Each version names who made it: the retract and revert of 2 came from "cli".
    EXPECT_EQ(exported.value().corrections[i].teacher,
              i == 1 ? "cli" : file.corrections[i].teacher);
  }
  // An export as of a revision, imported into a new file, gives the same live set.
  r = cli({"export", dir_.file("at6.json"), "--as-of", "6"});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(
      formats::read_corrections_file(dir_.file("at6.json"), config_).value().corrections.size(),
      6U);

  r = cli({"stats"});
  EXPECT_NE(r.out.find("revision        8"), std::string::npos) << r.out;
  r = cli({"check"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // A bad import names the problem and stores nothing.
  std::ofstream(dir_.file("bad.json"))
      << R"({"format": "cdemo-corrections", "version": 1, "corrections": [{"id": 1}]})";
  r = cli({"import", dir_.file("bad.json")});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(cli({"stats"}).out.find("revision        8") != std::string::npos, true);
}

// Issue 26: `export c.db` while the store served c.db exited 0 and the next start found
// "not an SQLite database" (100 acknowledged corrections gone); `export c.db-wal` and a
// kill -9 lost all 30. An export never lands on the database, its side files or its
// lock, however they are spelled (a symlink, another path); a FIFO is written through
// or refused, never replaced.
TEST_F(StoreCliTest, ExportNeverReplacesTheServedDatabaseItsSideFilesOrAFifo) {
  const std::string in = dir_.file("in.json");
  ASSERT_TRUE(formats::write_corrections_file(in, sample_file(4)).ok());
  ASSERT_EQ(cli({"import", in, "--create"}).exit_code, 0);
  StoreProcess store(dir_, db_, "store");
  dds::Participant participant(dds_options(), "cli_test_export");
  store_client::StoreClient client(participant, 9, config_);
  ASSERT_TRUE(client.wait_for_store(10s)) << store.process().stderr_text();
  std::filesystem::create_symlink(db_, dir_.file("link.json"));
  ASSERT_EQ(::mkfifo(dir_.file("out.fifo").c_str(), 0600), 0);
  const std::vector<std::string> targets{db_,
                                         db_ + "-wal",
                                         db_ + "-shm",
                                         db_ + ".lock",
                                         dir_.file("./c.db"),
                                         dir_.file("link.json"),
                                         dir_.file("out.fifo"),
                                         ""};
  for (const auto& target : targets) {
    const auto r = cli({"export", target});
    EXPECT_EQ(r.exit_code, 1) << "export " << target << ":\n" << r.err;
    EXPECT_NE(r.err.find(target.empty() ? "the output path is empty" : target), std::string::npos)
        << r.err;
  }
  struct stat st {};
  ASSERT_EQ(::lstat(dir_.file("out.fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
  // The store still serves and keeps what it acknowledges, through a restart.
  for (int i = 0; i < 5; ++i) {
    const auto out = client.add(core::DecisionPoint::kAction, random_state(rng_, config_),
                                core::Choice{core::Action::kShoot, -1}, 1, "t", 5s);
    ASSERT_TRUE(out.accepted()) << out.reason;
  }
  ASSERT_EQ(store.process().stop(SIGTERM, 10s), 0) << store.process().stderr_text();
  const auto listed = cli({"list"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_NE(listed.out.find("revision 9: 9 live"), std::string::npos) << listed.out;
  // A plain file is still exported to.
  const auto ok = cli({"export", dir_.file("out.json")});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

TEST_F(StoreCliTest, WritesGoThroughTheRunningStoreSoRobotsSeeThem) {
  const std::string in = dir_.file("in.json");
  ASSERT_TRUE(formats::write_corrections_file(in, sample_file(3)).ok());
  StoreProcess store(dir_, db_, "store");
  dds::Participant participant(dds_options(), "cli_test_robot");
  store_client::LiveCorrectionSet robot(participant, 5, config_, "");
  ASSERT_TRUE(robot.store_status().wait_reachable(10s)) << store.process().stderr_text();
  auto r = cli({"import", in});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("through it"), std::string::npos) << r.err;
  ASSERT_TRUE(robot.wait_for_revision(3, 5s));
  r = cli({"retract", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  ASSERT_TRUE(robot.wait_for_revision(4, 5s));
  EXPECT_EQ(robot.size(), 2U);
  r = cli({"revert", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  ASSERT_TRUE(robot.wait_for_revision(5, 5s));
  EXPECT_EQ(robot.size(), 3U);
  // Reads work on the file while the store serves it.
  r = cli({"list", "--as-of", "4"});
  EXPECT_NE(r.out.find("revision 4: 2 live"), std::string::npos) << r.out;
  EXPECT_EQ(store.process().stop(SIGTERM, 5s), 0) << store.process().stderr_text();
}

// Issue 12, "wrong database": a write without --db goes to the store serving the
// domain; with --db it writes that file, saying so when the domain's store serves
// another database, and refuses when it serves this very one (a copy on another host).
TEST_F(StoreCliTest, WritesFindTheStoreServingTheDomainAndNeverForkItsDatabase) {
  // The probe returns as soon as the store answers; a loaded machine may need more
  // than the default second for the first status.
  const std::string kProbe = "10000";
  const std::string in = dir_.file("in.json");
  ASSERT_TRUE(formats::write_corrections_file(in, sample_file(2)).ok());
  ASSERT_EQ(cli({"import", in, "--create"}).exit_code, 0);
  std::filesystem::copy_file(db_, dir_.file("copy.db"));  // the same database, elsewhere
  const std::string other = dir_.file("other.db");
  ASSERT_EQ(run_store_command(dir_, {"import", in, "--create", "--db", other}, "o1").exit_code, 0);
  StoreProcess store(dir_, db_, "store");
  dds::Participant participant(dds_options(), "cli_test_robot");
  store_client::LiveCorrectionSet robot(participant, 5, config_, "");
  ASSERT_TRUE(robot.wait_for_revision(2, 10s)) << store.process().stderr_text();

  auto r = run_store_command(dir_, {"import", in, "--probe-ms", kProbe},
                             "no_db");  // no --db: the served one
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("writing through it"), std::string::npos) << r.err;
  ASSERT_TRUE(robot.wait_for_revision(4, 5s)) << robot.revision();

  const std::string copy_before = read_bytes(dir_.file("copy.db"));
  r = run_store_command(dir_, {"import", in, "--probe-ms", kProbe, "--db", dir_.file("copy.db")},
                        "copy");
  EXPECT_NE(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("would fork it"), std::string::npos) << r.err;
  EXPECT_EQ(read_bytes(dir_.file("copy.db")), copy_before);

  r = run_store_command(dir_, {"import", in, "--probe-ms", kProbe, "--db", other}, "other");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.err.find("serves another database"), std::string::npos) << r.err;
  EXPECT_NE(run_store_command(dir_, {"stats", "--db", other}, "s1").out.find("revision        4"),
            std::string::npos);

  r = run_store_command(dir_, {"import", in, "--remote", "--db", other}, "remote");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  ASSERT_TRUE(robot.wait_for_revision(6, 5s)) << robot.revision();
  EXPECT_EQ(store.process().stop(SIGTERM, 5s), 0) << store.process().stderr_text();
}

TEST_F(StoreCliTest, FilesThatAreNotOursAreRefusedUnchanged) {
  const std::string text = dir_.file("notes.txt");
  std::ofstream(text) << "this is not a database\n";
  expect_refused(text, "not an SQLite database");

  // Another application's SQLite database.
  const std::string other = dir_.file("other.db");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(
      sqlite3_exec(raw, "CREATE TABLE t(x); INSERT INTO t VALUES(1);", nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(raw);
  expect_refused(other, "another schema");

  // One of ours from a newer version.
  const std::string newer = dir_.file("newer.db");
  ASSERT_TRUE(write_schema_v1_file(newer, {}).ok());
  ASSERT_EQ(sqlite3_open(newer.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "PRAGMA user_version = 9", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  expect_refused(newer, "newer");
}

TEST_F(StoreCliTest, ACorruptedFileIsRefusedUnchanged) {
  {
    store::StoreOptions options;
    options.db_path = db_;
    auto db = store::CorrectionStore::open(options);
    ASSERT_TRUE(db.ok());
    std::vector<store::ChangeRequest> batch;
    for (int i = 0; i < 300; ++i) {
      store::ChangeRequest r;
      r.client_id = 1;
      r.request_id = static_cast<std::uint64_t>(i + 1);
      r.state = random_state(rng_, config_);
      r.teacher = std::string(60, 'x');
      batch.push_back(r);
    }
    ASSERT_EQ(db.value()->commit(batch).back().status, store::ChangeOutcome::Status::kCommitted);
    ASSERT_TRUE(db.value()->checkpoint().ok());
  }
  ASSERT_GT(std::filesystem::file_size(db_), 5U * 4096U);
  {
    // Garbage over the middle pages (b-tree pages of the versions table).
    std::fstream f(db_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(3 * 4096 + 100);
    std::mt19937_64 noise(9);
    for (int i = 0; i < 2 * 4096; ++i) f.put(static_cast<char>(noise()));
  }
  expect_refused(db_, "corrupt");
  auto r = cli({"check"});
  EXPECT_NE(r.exit_code, 0);
}

TEST_F(StoreCliTest, TheStoreMigratesAnOlderSchemaAtStart) {
  std::vector<core::Correction> old;
  for (const auto& c : sample_file(4).corrections) old.push_back(c);
  ASSERT_TRUE(write_schema_v1_file(db_, old).ok());
  {
    StoreProcess store(dir_, db_, "store");
    dds::Participant participant(dds_options(), "migrate_robot");
    store_client::LiveCorrectionSet robot(participant, 5, config_, "");
    ASSERT_TRUE(robot.wait_for_revision(4, 10s)) << store.process().stderr_text();
    EXPECT_EQ(robot.size(), 4U);
    EXPECT_EQ(store.process().stop(SIGTERM, 5s), 0);
  }
  auto r = cli({"stats"});
  EXPECT_NE(r.out.find("schema version  " + std::to_string(store::kSchemaVersion)),
            std::string::npos)
      << r.out;
  EXPECT_EQ(cli({"check"}).exit_code, 0);
}

}  // namespace
}  // namespace cdemo::store_test
