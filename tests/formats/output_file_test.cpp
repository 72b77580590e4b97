// The rules every output follows (util/output_file.hpp, issue 26): never onto an SQLite
// database or its side files, a device or FIFO written through (never replaced), a
// symlink followed, every step checked.
#include "cdemo/util/output_file.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "cdemo/formats/json_formats.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A real WAL-mode SQLite database with a row, its -wal kept (the connection stays open,
// as a serving store's does).
class OpenDatabase {
 public:
  explicit OpenDatabase(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
    exec("PRAGMA journal_mode=WAL; CREATE TABLE t(x); INSERT INTO t VALUES (42);");
  }
  ~OpenDatabase() { sqlite3_close(db_); }
  OpenDatabase(const OpenDatabase&) = delete;
  OpenDatabase& operator=(const OpenDatabase&) = delete;
  void exec(const char* sql) {
    EXPECT_EQ(sqlite3_exec(db_, sql, nullptr, nullptr, nullptr), SQLITE_OK);
  }

 private:
  sqlite3* db_ = nullptr;
};

bool is_regular(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

TEST(OutputFile, NeverReplacesAnSqliteDatabaseOrItsSideFiles) {
  test::TempDir dir;
  const std::string db = dir.file("c.db");
  OpenDatabase open(db);
  ASSERT_TRUE(fs::exists(db + "-wal"));
  const std::string db_bytes = read_all(db);
  const std::string wal_bytes = read_all(db + "-wal");
  for (const std::string& target : {db, db + "-wal", db + "-shm", db + "-journal"}) {
    auto written = formats::write_text_file_durably(target, "{}\n");
    ASSERT_FALSE(written.ok()) << target << " was replaced";
    EXPECT_NE(written.error().message.find("SQLite"), std::string::npos) << written.error().message;
  }
  EXPECT_EQ(read_all(db), db_bytes);
  EXPECT_EQ(read_all(db + "-wal"), wal_bytes);
  EXPECT_FALSE(fs::exists(db + "-journal"));
  // Through a symlink and a hard link too.
  fs::create_symlink(db, dir.file("link.json"));
  fs::create_hard_link(db, dir.file("hard.json"));
  EXPECT_FALSE(formats::write_text_file_durably(dir.file("link.json"), "{}\n").ok());
  EXPECT_FALSE(formats::write_text_file_durably(dir.file("hard.json"), "{}\n").ok());
  EXPECT_EQ(read_all(db), db_bytes);
}

TEST(OutputFile, TheProtectedPathsAreRefusedEvenBeforeTheyHoldAnything) {
  test::TempDir dir;
  const std::string db = dir.file("fresh.db");
  { std::ofstream touch(db); }  // a database not written yet: no header to see
  for (const auto& p : util::database_paths(db)) {
    auto written = util::write_output_file(p, "x", util::database_paths(db));
    EXPECT_FALSE(written.ok()) << p;
  }
  // Spelled another way: the same file.
  auto written = util::write_output_file(dir.file("./fresh.db-wal"), "x", util::database_paths(db));
  EXPECT_FALSE(written.ok());
  EXPECT_FALSE(fs::exists(db + "-wal"));
}

TEST(OutputFile, AFifoIsWrittenThroughWhenReadAndRefusedAtOnceWhenNot) {
  test::TempDir dir;
  const std::string fifo = dir.file("out.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No reader: refused at once, not blocked on, and still a FIFO.
  auto written = formats::write_text_file_durably(fifo, "hello\n");
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message.find("FIFO"), std::string::npos) << written.error().message;
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced";
  // A reader: the bytes go through it.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  ASSERT_TRUE(formats::write_text_file_durably(fifo, "hello\n").ok());
  char buffer[16] = {};
  EXPECT_EQ(::read(reader, buffer, sizeof buffer), 6);
  EXPECT_EQ(std::string(buffer), "hello\n");
  ::close(reader);
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(OutputFile, ACharacterDeviceIsWrittenThroughAndItsErrorsReported) {
  ASSERT_TRUE(util::write_output_file("/dev/null", "bytes").ok());
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  if (::access("/dev/full", W_OK) == 0) {
    auto full = util::write_output_file("/dev/full", "bytes");
    ASSERT_FALSE(full.ok());
    EXPECT_NE(full.error().message.find("No space"), std::string::npos) << full.error().message;
    ASSERT_EQ(::stat("/dev/full", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
  }
}

TEST(OutputFile, ASymlinkIsFollowedAndStaysALink) {
  test::TempDir dir;
  const std::string real = dir.file("real.json");
  { std::ofstream(real) << "old"; }
  const std::string link = dir.file("link.json");
  fs::create_symlink("real.json", link);
  ASSERT_TRUE(formats::write_text_file_durably(link, "new").ok());
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_all(real), "new");
  // A dangling link creates its target.
  const std::string dangling = dir.file("dangling.json");
  fs::create_symlink("made.json", dangling);
  ASSERT_TRUE(formats::write_text_file_durably(dangling, "made").ok());
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_TRUE(is_regular(dir.file("made.json")));
  EXPECT_EQ(read_all(dir.file("made.json")), "made");
}

TEST(OutputFile, PlainFilesAreReplacedWithNoTemporaryLeftAndBadPathsNamed) {
  test::TempDir dir;
  const std::string out = dir.file("out.json");
  { std::ofstream(out) << "old"; }
  // A file named like the old fixed temporary is not touched.
  { std::ofstream(out + ".tmp") << "keep"; }
  ASSERT_TRUE(formats::write_text_file_durably(out, "new").ok());
  EXPECT_EQ(read_all(out), "new");
  EXPECT_EQ(read_all(out + ".tmp"), "keep");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 2U);
  auto empty = formats::write_text_file_durably("", "x");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "the output path is empty");
  auto folder = formats::write_text_file_durably(dir.path().string(), "x");
  ASSERT_FALSE(folder.ok());
  EXPECT_NE(folder.error().message.find("is a directory"), std::string::npos);
  auto missing = formats::write_text_file_durably(dir.file("no/such/out.json"), "x");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("does not exist"), std::string::npos);
}

TEST(OutputFile, WithoutCommitTheTargetIsLeftAsItWas) {
  test::TempDir dir;
  const std::string out = dir.file("out.jsonl");
  { std::ofstream(out) << "old"; }
  {
    util::OutputFile file;
    ASSERT_TRUE(file.open(out).ok());
    ASSERT_TRUE(file.write("partial").ok());
  }
  EXPECT_EQ(read_all(out), "old");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1U);
}

}  // namespace
}  // namespace cdemo

namespace cdemo {
namespace {

TEST(SafeFileName, KeepsPlainNamesAndNeutralisesPaths) {
  EXPECT_EQ(util::safe_file_name("case1"), "case1");
  EXPECT_EQ(util::safe_file_name("../../etc/passwd"), "_.._.._etc_passwd");
  EXPECT_EQ(util::safe_file_name("-rf"), "_-rf");
  EXPECT_EQ(util::safe_file_name(""), "_");
  EXPECT_EQ(util::safe_file_name("a b\nc"), "a_b_c");
  EXPECT_EQ(util::safe_file_name(std::string(100, 'x')).size(), 64U);
}

}  // namespace
}  // namespace cdemo
