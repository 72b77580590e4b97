// The store when storage fails or is not its to change (issue 13): a read-only
// database, a full disk, a final checkpoint that cannot finish, read-only commands
// that must leave the file as it was, and import refusing to make a database where
// none is. Real store processes, real SQLite files; tests run as root, so a real
// EACCES/EROFS comes from `setpriv --reuid=nobody` and a tmpfs in a private mount
// namespace (`unshare -m`), each skipped with a message where it is not available.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>

#include "cdemo/store/store.hpp"
#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

namespace fs = std::filesystem;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool can_run_as_nobody() {
  return geteuid() == 0 && fs::exists("/usr/bin/setpriv") &&
         std::system("/usr/bin/setpriv --reuid=nobody --regid=nogroup --clear-groups true") == 0;
}

std::vector<std::string> as_nobody(std::vector<std::string> args) {
  std::vector<std::string> out{"--reuid=nobody", "--regid=nogroup", "--clear-groups"};
  out.insert(out.end(), args.begin(), args.end());
  return out;
}

class StoreStorageTest : public ::testing::Test {
 protected:
  // A database with `count` corrections, written through the engine (no -wal left).
  void make_database(const std::string& path, int count) {
    store::StoreOptions options;
    options.db_path = path;
    auto db = store::CorrectionStore::open(options);
    ASSERT_TRUE(db.ok()) << db.error().message;
    std::vector<store::ChangeRequest> adds;
    for (int i = 0; i < count; ++i) {
      store::ChangeRequest r;
      r.client_id = 1;
      r.request_id = static_cast<std::uint64_t>(i + 1);
      r.state = random_state(rng_, config_);
      adds.push_back(r);
    }
    for (const auto& out : db.value()->commit(adds)) {
      ASSERT_EQ(out.status, store::ChangeOutcome::Status::kCommitted) << out.reason;
    }
    ASSERT_TRUE(db.value()->checkpoint().ok());
  }
  CommandResult cli(std::vector<std::string> args, const std::string& db) {
    args.push_back("--db");
    args.push_back(db);
    return run_store_command(dir_, args, "cli" + std::to_string(++runs_));
  }
  msg::CorrectionSubmit an_add() {
    return store_client::StoreClient::make_add(core::DecisionPoint::kAction,
                                               random_state(rng_, config_),
                                               core::Choice{core::Action::kShoot, -1}, 1, "t");
  }

  // A database of 2 corrections that is root's (0644) in a folder open to all (for the
  // lock file), served by a store running as nobody: a real read-only file.
  std::unique_ptr<test::ChildProcess> start_read_only_store(const std::string& db, int domain) {
    fs::create_directories(fs::path(db).parent_path());
    make_database(db, 2);
    fs::permissions(fs::path(db).parent_path(), fs::perms::all | fs::perms::sticky_bit);
    return std::make_unique<test::ChildProcess>(
        "/usr/bin/setpriv",
        as_nobody({store_binary(), "--db", db, "--domain", std::to_string(domain), "--log-level",
                   "info"}),
        dir_.file("store"));
  }
  // The store on a 2 MB tmpfs in a private mount namespace (the tmpfs dies with it),
  // `filler_bytes` of it taken first; after the store stops, the tmpfs's used KB
  // ("used_kb N") and `stats` of what it kept, in the same namespace. Exit 77: no tmpfs.
  std::unique_ptr<test::ChildProcess> start_on_small_disk(int domain, std::size_t filler_bytes,
                                                          int reserve_mb) {
    const fs::path mount = dir_.path() / "small";
    fs::create_directories(mount);
    const std::string m = "'" + mount.string() + "'";
    const std::string db = "'" + (mount / "c.db").string() + "'";
    const std::string store = "'" + store_binary() + "'";
    const std::string script = "mount -t tmpfs -o size=2m cdemo_small " + m +
                               " || exit 77; head -c " + std::to_string(filler_bytes) +
                               " /dev/zero > " + m + "/filler; " + store + " --db " + db +
                               " --disk-reserve-mb " + std::to_string(reserve_mb) +
                               " --log-level info --domain " + std::to_string(domain) +
                               " & pid=$!; trap 'kill -TERM $pid' TERM; wait $pid; code=$?; "
                               "if [ $code -gt 128 ]; then wait $pid; code=$?; fi; df -k " +
                               m + " | tail -1 | awk '{print \"used_kb \" $3}'; " + store +
                               " stats --db " + db + "; exit $code";
    return std::make_unique<test::ChildProcess>(
        "/usr/bin/unshare",
        std::vector<std::string>{"-m", "--propagation", "private", "sh", "-c", script},
        dir_.file("store"));
  }
  // Submits one at a time (each one-add transaction grows the WAL by a few pages) until
  // the store refuses one; returns how many it committed, and the refusal.
  std::uint64_t submit_until_refused(store_client::StoreClient& client,
                                     store_client::SubmitOutcome& refused) {
    std::uint64_t committed = 0;
    for (int i = 0; i < 20000; ++i) {
      const auto outcome = client.submit(an_add(), 10s);
      if (outcome.status != store_client::SubmitOutcome::Status::kCommitted) {
        refused = outcome;
        break;
      }
      ++committed;
    }
    return committed;
  }

  test::TempDir dir_;
  core::DecisionConfig config_;
  std::mt19937_64 rng_{13};
  int runs_ = 0;
};

TEST_F(StoreStorageTest, AReadOnlyDatabaseAnswersRetryLaterAndTheStoreSaysUnhealthy) {
  if (!can_run_as_nobody()) GTEST_SKIP() << "needs root and setpriv to run the store as nobody";
  const std::string db = dir_.file("shared/c.db");
  const int domain = test::unique_domain_id();
  auto started = start_read_only_store(db, domain);
  auto& store = *started;
  const std::string before = read_bytes(db);
  dds::DdsOptions options;
  options.domain_id = domain;
  dds::Participant participant(options, "readonly_client");
  store_client::StoreClient client(participant, 7, config_);
  store_client::StoreStatusMonitor status(participant);
  ASSERT_TRUE(client.wait_for_store(10s)) << store.stderr_text();
  const auto outcome = client.submit(an_add(), 3s);
  EXPECT_EQ(outcome.status, store_client::SubmitOutcome::Status::kRetryLater)
      << store_client::to_string(outcome.status) << ": " << outcome.reason << "\n"
      << store.stderr_text();
  EXPECT_EQ(outcome.reason.rfind("retry later: ", 0), 0U) << outcome.reason;
  EXPECT_NE(outcome.reason.find("readonly"), std::string::npos) << outcome.reason;
  ASSERT_TRUE(test::wait_until([&] { return status.health() == "unhealthy"; }, 5s))
      << status.health() << "\n"
      << store.stderr_text();
  EXPECT_NE(status.reason().find("readonly"), std::string::npos) << status.reason();
  // No flapping: it stays unhealthy while the file stays read-only.
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(status.health(), "unhealthy");
    std::this_thread::sleep_for(50ms);
  }
  store.stop(SIGTERM, 10s);
  const std::string log = store.stderr_text();
  const auto first = log.find("store UNHEALTHY");
  EXPECT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("store UNHEALTHY", first + 1), std::string::npos) << "logged twice:\n" << log;
  EXPECT_EQ(read_bytes(db), before) << "the read-only database was changed";
  EXPECT_NE(cli({"stats"}, db).out.find("revision        2"), std::string::npos);
}

// Issue 26: `status` said HEALTHY on a read-only file until the first submission
// failed. The store probes its storage at start: with no submission at all, `status`
// exits 1 and prints why; the empty side files a read-only store leaves are not
// reported as "the committed data is still in c.db-wal".
TEST_F(StoreStorageTest, StatusSaysUnhealthyWithItsReasonOnAReadOnlyFileBeforeAnySubmission) {
  if (!can_run_as_nobody()) GTEST_SKIP() << "needs root and setpriv to run the store as nobody";
  const int domain = test::unique_domain_id();
  auto started = start_read_only_store(dir_.file("shared/c.db"), domain);
  auto& store = *started;
  dds::DdsOptions options;
  options.domain_id = domain;
  dds::Participant participant(options, "readonly_status");
  store_client::StoreStatusMonitor monitor(participant);
  ASSERT_TRUE(monitor.wait_reachable(10s)) << store.stderr_text();
  test::ChildProcess status(store_binary(),
                            {"status", "--timeout", "10", "--domain", std::to_string(domain)},
                            dir_.file("status"));
  EXPECT_EQ(status.wait(30s), 1) << status.stdout_text() << status.stderr_text();
  EXPECT_NE(status.stdout_text().find("unhealthy"), std::string::npos) << status.stdout_text();
  EXPECT_NE(status.stdout_text().find("reason: "), std::string::npos) << status.stdout_text();
  EXPECT_NE(status.stdout_text().find("readonly"), std::string::npos) << status.stdout_text();
  EXPECT_NE(status.stdout_text().find("DDS Security: off"), std::string::npos)
      << status.stdout_text();
  (void)store.stop(SIGTERM, 10s);
  EXPECT_EQ(store.stderr_text().find("the committed data is still in"), std::string::npos)
      << store.stderr_text();
}

TEST_F(StoreStorageTest, ADiskNearlyFullIsRefusedBeforeItIsFullAndNothingAcknowledgedIsLost) {
  if (geteuid() != 0 || !fs::exists("/usr/bin/unshare")) {
    GTEST_SKIP() << "needs root and unshare for a tmpfs in a private mount namespace";
  }
  const int domain = test::unique_domain_id();
  // 1 MB in reserve.
  auto started = start_on_small_disk(domain, 0, 1);
  auto& store = *started;
  dds::DdsOptions options;
  options.domain_id = domain;
  dds::Participant participant(options, "disk_client");
  store_client::StoreClient client(participant, 8, config_);
  store_client::StoreStatusMonitor status(participant);
  if (!client.wait_for_store(10s)) {
    const int code = store.wait(5s);
    if (code == 77) GTEST_SKIP() << "cannot mount a tmpfs here: " << store.stderr_text();
    FAIL() << "store not reachable: " << store.stderr_text();
  }
  store_client::SubmitOutcome refused;
  const std::uint64_t committed = submit_until_refused(client, refused);
  ASSERT_GT(committed, 0U) << store.stderr_text();
  EXPECT_EQ(refused.status, store_client::SubmitOutcome::Status::kRetryLater)
      << store_client::to_string(refused.status) << ": " << refused.reason;
  EXPECT_NE(refused.reason.find("retry later: disk nearly full"), std::string::npos)
      << refused.reason;
  EXPECT_TRUE(test::wait_until([&] { return status.health() == "unhealthy"; }, 5s));
  EXPECT_NE(status.reason().find("disk nearly full"), std::string::npos) << status.reason();
  // The reserve leaves room for the final checkpoint: a clean stop, every ack kept.
  EXPECT_EQ(store.stop(SIGTERM, 20s), 0) << store.stderr_text();
  EXPECT_NE(store.stdout_text().find("revision        " + std::to_string(committed) + "\n"),
            std::string::npos)
      << committed << " acknowledged; stats:\n"
      << store.stdout_text() << store.stderr_text();
}

// Issue 26: the check counted the WAL as needed room but never checkpointed it, so with
// no reserve and 600 KB of filler on a 2 MB tmpfs the store refused everything at 46
// corrections with the disk half used, until a restart. The store now folds the WAL
// into the file to make room and goes on until the disk is really nearly full.
TEST_F(StoreStorageTest, AGrowingWalIsCheckpointedToMakeRoomInsteadOfStallingHalfFull) {
  if (geteuid() != 0 || !fs::exists("/usr/bin/unshare")) {
    GTEST_SKIP() << "needs root and unshare for a tmpfs in a private mount namespace";
  }
  const int domain = test::unique_domain_id();
  auto started = start_on_small_disk(domain, 600 * 1024, 0);
  auto& store = *started;
  dds::DdsOptions options;
  options.domain_id = domain;
  dds::Participant participant(options, "disk_client");
  store_client::StoreClient client(participant, 8, config_);
  if (!client.wait_for_store(10s)) {
    const int code = store.wait(5s);
    if (code == 77) GTEST_SKIP() << "cannot mount a tmpfs here: " << store.stderr_text();
    FAIL() << "store not reachable: " << store.stderr_text();
  }
  store_client::SubmitOutcome refused;
  const std::uint64_t committed = submit_until_refused(client, refused);
  EXPECT_NE(refused.reason.find("disk nearly full"), std::string::npos) << refused.reason;
  (void)store.stop(SIGTERM, 20s);
  const std::string out = store.stdout_text();
  // Every acknowledged correction kept.
  EXPECT_NE(out.find("revision        " + std::to_string(committed) + "\n"), std::string::npos)
      << committed << " acknowledged; stats:\n"
      << out << store.stderr_text();
  // Refused only once the 2048 KB were nearly all used (the old check: about half).
  const auto at = out.find("used_kb ");
  ASSERT_NE(at, std::string::npos) << out << store.stderr_text();
  const int used_kb = std::stoi(out.substr(at + 8));
  std::cout << committed << " corrections committed, " << used_kb << " KB of 2048 used\n";
  EXPECT_GT(used_kb, 1500) << committed << " corrections; " << store.stderr_text();
}

TEST_F(StoreStorageTest, AFailedFinalCheckpointIsLoggedAndTheExitCodeIsNotZero) {
  const std::string db = dir_.file("c.db");
  const int domain = test::unique_domain_id();
  test::ChildProcess store(store_binary(),
                           {"--db", db, "--domain", std::to_string(domain), "--log-level", "info"},
                           dir_.file("store"));
  dds::DdsOptions options;
  options.domain_id = domain;
  {
    dds::Participant participant(options, "checkpoint_client");
    store_client::StoreClient client(participant, 9, config_);
    ASSERT_TRUE(client.wait_for_store(10s)) << store.stderr_text();
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(client.submit(an_add(), 5s).accepted());
  }
  // A reader holding a snapshot of the WAL: TRUNCATE cannot finish (SQLITE_BUSY).
  sqlite3* reader = nullptr;
  ASSERT_EQ(sqlite3_open_v2(db.c_str(), &reader, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  ASSERT_EQ(
      sqlite3_exec(reader, "BEGIN; SELECT COUNT(*) FROM versions;", nullptr, nullptr, nullptr),
      SQLITE_OK);
  const int code = store.stop(SIGTERM, 20s);
  sqlite3_exec(reader, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(reader);
  EXPECT_EQ(code, 1) << store.stderr_text();
  EXPECT_NE(store.stderr_text().find("final checkpoint failed"), std::string::npos)
      << store.stderr_text();
  EXPECT_NE(store.stderr_text().find("database is locked"), std::string::npos)
      << store.stderr_text();
  // Nothing is lost: the data is in the -wal, and the next open reads it.
  EXPECT_NE(cli({"stats"}, db).out.find("revision        3"), std::string::npos);
}

TEST_F(StoreStorageTest, ReadOnlyCommandsLeaveTheFileByteForByteAndRefuseMissingOrEmptyFiles) {
  const std::string db = dir_.file("c.db");
  make_database(db, 4);
  // A database in rollback-journal mode: a read must not switch it to WAL.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  const std::string before = read_bytes(db);
  const std::vector<std::vector<std::string>> reads{
      {"list"},           {"list", "--limit", "2"},
      {"list", "--json"}, {"stats"},
      {"check"},          {"show", "2"},
      {"diff", "1", "3"}, {"export", dir_.file("out.json")}};
  for (const auto& args : reads) {
    const auto r = cli(args, db);
    EXPECT_EQ(r.exit_code, 0) << args.front() << ": " << r.err;
    EXPECT_EQ(read_bytes(db), before) << args.front() << " changed the file";
    EXPECT_FALSE(fs::exists(db + "-wal")) << args.front() << " made a -wal";
  }
  EXPECT_NE(cli({"list", "--limit", "2"}, db).out.find("4 live corrections"), std::string::npos);

  const std::string empty = dir_.file("empty.db");
  std::ofstream(empty).close();
  const std::string missing = dir_.file("missing.db");
  for (const auto& args : reads) {
    auto r = cli(args, empty);
    EXPECT_NE(r.exit_code, 0) << args.front();
    EXPECT_NE(r.err.find("empty file"), std::string::npos) << r.err;
    r = cli(args, missing);
    EXPECT_NE(r.exit_code, 0) << args.front();
    EXPECT_NE(r.err.find("no database exists"), std::string::npos) << r.err;
  }
  EXPECT_EQ(fs::file_size(empty), 0U);
  EXPECT_FALSE(fs::exists(missing));
}

TEST_F(StoreStorageTest, AUserWhoMayOnlyReadCanListAWalDatabase) {
  if (!can_run_as_nobody()) GTEST_SKIP() << "needs root and setpriv to read as nobody";
  const std::string db = dir_.file("c.db");
  make_database(db, 3);  // WAL mode, checkpointed; the folder is root's, 0755
  const std::string before = read_bytes(db);
  test::ChildProcess list("/usr/bin/setpriv",
                          as_nobody({store_binary(), "list", "--db", db, "--log-level", "warn"}),
                          dir_.file("nobody_list"));
  EXPECT_EQ(list.wait(30s), 0) << list.stderr_text();
  EXPECT_NE(list.stdout_text().find("3 live corrections"), std::string::npos)
      << list.stdout_text() << list.stderr_text();
  EXPECT_EQ(read_bytes(db), before);
}

TEST_F(StoreStorageTest, ImportRefusesAMissingFolderAndANewDatabaseWithoutCreate) {
  const std::string in = dir_.file("in.json");
  std::ofstream(in) << R"({"format": "cdemo-corrections", "version": 1, "revision": 0,
                          "corrections": []})";
  make_database(dir_.file("seed.db"), 1);
  ASSERT_EQ(cli({"export", in}, dir_.file("seed.db")).exit_code, 0);

  const std::string nowhere = dir_.file("no/such/folder/c.db");
  auto r = cli({"import", in, "--create"}, nowhere);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_.file("no")));

  const std::string fresh = dir_.file("fresh.db");
  r = cli({"import", in}, fresh);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no database exists"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--create"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fresh));

  r = cli({"import", in, "--create"}, fresh);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(cli({"stats"}, fresh).out.find("live            1"), std::string::npos);
}

}  // namespace
}  // namespace cdemo::store_test
