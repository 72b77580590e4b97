#include "cdemo/store/store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "cdemo/core/free_space.hpp"
#include "cdemo/core/similarity.hpp"
#include "cdemo/store/change_logic.hpp"

namespace cdemo::store {

namespace fs = std::filesystem;

namespace {

// ------------------------------------------------------------------ SQLite helpers

class Db {
 public:
  Db() = default;
  ~Db() { close(); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  Result<void> open(const std::string& path, int flags) {
    const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) {
      std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      close();
      return Error{path + ": " + message};
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, 5000);
    return ok_result();
  }
  void close() {
    if (db_ != nullptr) sqlite3_close_v2(db_);
    db_ = nullptr;
  }
  [[nodiscard]] sqlite3* raw() const { return db_; }
  [[nodiscard]] std::string message() const {
    return db_ != nullptr ? sqlite3_errmsg(db_) : "closed";
  }

  Result<void> exec(const std::string& sql) const {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      std::string text = error != nullptr ? error : message();
      sqlite3_free(error);
      return Error{text};
    }
    return ok_result();
  }

 private:
  sqlite3* db_ = nullptr;
};

class Stmt {
 public:
  Stmt(const Db& db, const char* sql) : db_(&db) {
    if (sqlite3_prepare_v3(db.raw(), sql, -1, SQLITE_PREPARE_PERSISTENT, &stmt_, nullptr) !=
        SQLITE_OK) {
      throw std::runtime_error(std::string("SQL prepare failed: ") + db.message() + " in: " + sql);
    }
  }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& checked(int rc, int index) {
    if (rc != SQLITE_OK) {
      throw std::runtime_error("SQL bind of parameter " + std::to_string(index) +
                               " failed: " + sqlite3_errstr(rc));
    }
    return *this;
  }
  Stmt& reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    return *this;
  }
  // Every bind is checked (issue 26): a failed one (SQLITE_NOMEM, SQLITE_TOOBIG, a bad
  // index) would otherwise leave NULL in that column and commit it.
  Stmt& bind(int i, std::int64_t v) { return checked(sqlite3_bind_int64(stmt_, i, v), i); }
  Stmt& bind_u(int i, std::uint64_t v) { return bind(i, static_cast<std::int64_t>(v)); }
  Stmt& bind(int i, double v) { return checked(sqlite3_bind_double(stmt_, i, v), i); }
  Stmt& bind(int i, const std::string& v) {
    return checked(
        sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT), i);
  }
  Stmt& bind_blob(int i, const void* data, std::size_t size) {
    return checked(sqlite3_bind_blob(stmt_, i, data, static_cast<int>(size), SQLITE_TRANSIENT), i);
  }
  // True with a row, false when done; throws on error.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(db_->message() + " (" + sqlite3_errstr(rc) + ")");
  }
  [[nodiscard]] std::int64_t i64(int c) const { return sqlite3_column_int64(stmt_, c); }
  [[nodiscard]] std::uint64_t u64(int c) const { return static_cast<std::uint64_t>(i64(c)); }
  [[nodiscard]] double real(int c) const { return sqlite3_column_double(stmt_, c); }
  [[nodiscard]] std::string text(int c) const {
    const auto* p = sqlite3_column_text(stmt_, c);
    return p != nullptr ? std::string(reinterpret_cast<const char*>(p),
                                      static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c)))
                        : std::string();
  }
  [[nodiscard]] std::string blob(int c) const {
    const void* p = sqlite3_column_blob(stmt_, c);
    const int n = sqlite3_column_bytes(stmt_, c);
    return p != nullptr ? std::string(static_cast<const char*>(p), static_cast<std::size_t>(n))
                        : std::string();
  }

 private:
  const Db* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kVersionColumns =
    "revision, correction_id, version, op, point, slot_dist, goal_flags, goal_angle, goal_dist, "
    "state_robot, state_time_ns, action, slot, author_robot, teacher, created_ns, live, kind";

const char* const kSchemaV1 = R"sql(
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE versions(
  revision INTEGER PRIMARY KEY,
  correction_id INTEGER NOT NULL,
  version INTEGER NOT NULL,
  op INTEGER NOT NULL,
  point INTEGER NOT NULL,
  slot_dist BLOB NOT NULL,
  goal_flags BLOB NOT NULL,
  goal_angle REAL NOT NULL,
  goal_dist REAL NOT NULL,
  state_robot INTEGER NOT NULL,
  state_time_ns INTEGER NOT NULL,
  action INTEGER NOT NULL,
  slot INTEGER NOT NULL,
  author_robot INTEGER NOT NULL,
  teacher TEXT NOT NULL,
  created_ns INTEGER NOT NULL,
  live INTEGER NOT NULL,
  UNIQUE(correction_id, version));
CREATE TABLE requests(
  client_id INTEGER NOT NULL,
  request_id INTEGER NOT NULL,
  revision INTEGER NOT NULL,
  correction_id INTEGER NOT NULL,
  PRIMARY KEY(client_id, request_id)) WITHOUT ROWID;
)sql";

// Schema 2 keeps the conflicts of each request (so a duplicate gets the original
// answer) and indexes versions by correction for history and as-of reads.
const char* const kMigrateV1ToV2 = R"sql(
ALTER TABLE requests ADD COLUMN conflicts TEXT NOT NULL DEFAULT '';
CREATE INDEX versions_by_correction ON versions(correction_id, revision);
)sql";

// Schema 3 keeps the conflicting pairs of the live set (so that `list` marks them
// without a scan) and the store's counters in meta (so that `stats` reads them), both
// updated in the transaction of every change.
const char* const kMigrateV2ToV3 = R"sql(
CREATE TABLE conflicts(
  low INTEGER NOT NULL,
  high INTEGER NOT NULL,
  PRIMARY KEY(low, high)) WITHOUT ROWID;
CREATE INDEX conflicts_by_high ON conflicts(high, low);
)sql";

// Schema 4 keys a request by (incarnation, request_id), so that request ids can be a
// counter within a random client incarnation (docs/topics.md, "Identities"). A
// request with an incarnation is stored with client_id 0, since the reply address
// is not part of its identity (a restarted robot resubmits its outbox from another
// address); older rows keep their client_id under incarnation 0 and still answer
// repeats of incarnation-less requests. It also gives the file a store_uuid.
const char* const kMigrateV3ToV4 = R"sql(
CREATE TABLE requests_v4(
  incarnation INTEGER NOT NULL,
  client_id INTEGER NOT NULL,
  request_id INTEGER NOT NULL,
  revision INTEGER NOT NULL,
  correction_id INTEGER NOT NULL,
  conflicts TEXT NOT NULL DEFAULT '',
  PRIMARY KEY(incarnation, client_id, request_id)) WITHOUT ROWID;
INSERT INTO requests_v4
  SELECT 0, client_id, request_id, revision, correction_id, conflicts FROM requests;
DROP TABLE requests;
ALTER TABLE requests_v4 RENAME TO requests;
)sql";

// Schema 5 keeps the teacher's approvals beside the corrections (docs/store.md,
// "Approvals"): a version's kind, 0 correction, 1 approval. Every older row is a
// correction. The counters of approvals are added to meta by finish_migration.
const char* const kMigrateV4ToV5 = R"sql(
ALTER TABLE versions ADD COLUMN kind INTEGER NOT NULL DEFAULT 0;
)sql";

constexpr std::array<const char*, 7> kCounterKeys{
    "count_corrections",    "count_live_action", "count_live_dribble",  "count_requests",
    "count_conflict_pairs", "count_approvals",   "count_live_approvals"};

std::array<std::uint64_t*, 7> counter_fields(StoreCounters& c) {
  return {&c.corrections,    &c.live_action, &c.live_dribble,  &c.requests,
          &c.conflict_pairs, &c.approvals,   &c.live_approvals};
}

bool is_approval(const core::Correction& c) { return c.kind == core::CorrectionKind::kApproval; }

// The newest version of every correction, as of ?1.
constexpr const char* kNewestAsOf =
    " FROM versions v WHERE v.revision = (SELECT MAX(w.revision) FROM versions w "
    "WHERE w.correction_id = v.correction_id AND w.revision <= ?1)";

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Random, not clock- or pid-seeded: two databases created at once must differ.
std::uint64_t random_store_uuid() {
  std::random_device device;
  for (;;) {
    const auto uuid =
        (static_cast<std::uint64_t>(device()) << 32U) ^ static_cast<std::uint64_t>(device());
    if (uuid != 0) return uuid;
  }
}

// meta('store_uuid') of a file created before schema 4 is drawn when it is migrated.
std::string insert_store_uuid_sql() {
  return "INSERT OR IGNORE INTO meta VALUES('store_uuid', '" + std::to_string(random_store_uuid()) +
         "')";
}

std::string encode_ids(const std::vector<std::uint64_t>& ids) {
  std::string out;
  for (auto id : ids) {
    if (!out.empty()) out += ',';
    out += std::to_string(id);
  }
  return out;
}

std::vector<std::uint64_t> decode_ids(const std::string& text) {
  std::vector<std::uint64_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(std::stoull(item));
  }
  return out;
}

void bind_version(Stmt& s, const core::Correction& c, ChangeOp op) {
  s.reset()
      .bind_u(1, c.revision)
      .bind_u(2, c.id)
      .bind(3, static_cast<std::int64_t>(c.version))
      .bind(4, static_cast<std::int64_t>(op))
      .bind(5, static_cast<std::int64_t>(c.point))
      .bind_blob(6, c.state.slot_dist.data(), c.state.slot_dist.size() * sizeof(float))
      .bind_blob(7, c.state.goal_flags.data(), c.state.goal_flags.size())
      .bind(8, static_cast<double>(c.state.goal_angle))
      .bind(9, static_cast<double>(c.state.goal_dist))
      .bind(10, static_cast<std::int64_t>(c.state.robot_id))
      .bind(11, c.state.time_ns)
      .bind(12, static_cast<std::int64_t>(c.choice.action))
      .bind(13, static_cast<std::int64_t>(c.choice.slot))
      .bind(14, static_cast<std::int64_t>(c.author_robot))
      .bind(15, c.teacher)
      .bind(16, c.created_ns)
      .bind(17, static_cast<std::int64_t>(c.live ? 1 : 0))
      .bind(18, static_cast<std::int64_t>(c.kind));
}

// Reads a versions row (kVersionColumns order) and checks it, so that a damaged
// row is reported rather than trusted.
Result<core::Correction> read_version(const Stmt& s, const core::DecisionConfig& config) {
  core::Correction c;
  c.revision = s.u64(0);
  c.id = s.u64(1);
  const std::string where =
      "revision " + std::to_string(c.revision) + " (correction " + std::to_string(c.id) + "): ";
  const auto version = s.i64(2);
  if (version < 1 || version > UINT32_MAX) return Error{where + "bad version"};
  c.version = static_cast<std::uint32_t>(version);
  const auto point = s.i64(4);
  if (point != 0 && point != 1) return Error{where + "bad decision point"};
  c.point = static_cast<core::DecisionPoint>(point);
  const std::string dist = s.blob(5);
  if (dist.size() % sizeof(float) != 0) return Error{where + "bad slot_dist blob"};
  c.state.slot_dist.resize(dist.size() / sizeof(float));
  std::memcpy(c.state.slot_dist.data(), dist.data(), dist.size());
  const std::string flags = s.blob(6);
  c.state.goal_flags.assign(flags.begin(), flags.end());
  c.state.goal_angle = static_cast<float>(s.real(7));
  c.state.goal_dist = static_cast<float>(s.real(8));
  c.state.robot_id = static_cast<std::uint32_t>(s.i64(9));
  c.state.time_ns = s.i64(10);
  if (auto valid = core::validate_state(c.state, config); !valid) {
    return Error{where + "state: " + valid.error().message};
  }
  const auto action = s.i64(11);
  if (action != 0 && action != 1) return Error{where + "bad action"};
  c.choice.action = static_cast<core::Action>(action);
  c.choice.slot = static_cast<int>(s.i64(12));
  if (c.point == core::DecisionPoint::kDribbleDirection &&
      (c.choice.slot < 0 || c.choice.slot >= config.slot_count)) {
    return Error{where + "slot " + std::to_string(c.choice.slot) + " out of range"};
  }
  c.author_robot = static_cast<std::uint32_t>(s.i64(13));
  c.teacher = s.text(14);
  c.created_ns = s.i64(15);
  c.live = s.i64(16) != 0;
  const auto kind = s.i64(17);
  if (kind != 0 && kind != 1) return Error{where + "bad kind"};
  c.kind = static_cast<core::CorrectionKind>(kind);
  return c;
}

Result<std::int64_t> pragma_int(const Db& db, const char* pragma) {
  try {
    Stmt s(db, pragma);
    if (!s.step()) return Error{std::string(pragma) + " returned nothing"};
    return s.i64(0);
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
}

Result<void> create_schema_v1(const Db& db) {
  if (auto r = db.exec(kSchemaV1); !r) return r;
  if (auto r = db.exec("PRAGMA application_id = " + std::to_string(kApplicationId)); !r) return r;
  return db.exec("PRAGMA user_version = 1");
}

}  // namespace

std::string_view to_string(ChangeOp op) {
  switch (op) {
    case ChangeOp::kAdd:
      return "add";
    case ChangeOp::kSupersede:
      return "supersede";
    case ChangeOp::kRetract:
      return "retract";
    case ChangeOp::kRevert:
      return "revert";
  }
  return "unknown";
}

ChangeRequest add_request(const core::Correction& c) {
  ChangeRequest r;
  r.op = ChangeOp::kAdd;
  r.point = c.point;
  r.state = c.state;
  r.choice = c.choice;
  r.kind = c.kind;
  r.author_robot = c.author_robot;
  r.teacher = c.teacher;
  return r;
}

Result<void> engine_accepts(const StorageEngine& engine, const ChangeRequest& r) {
  if (r.op == ChangeOp::kAdd && r.kind == core::CorrectionKind::kApproval &&
      !engine.keeps_approvals()) {
    return Error{"kind: the " + engine.engine_name() +
                 " engine does not keep approvals (docs/store.md, \"Approvals\"); the SQLite "
                 "engine does"};
  }
  return ok_result();
}

Result<void> validate_request(const ChangeRequest& r, const core::DecisionConfig& config) {
  if (r.client_id == 0) return Error{"client_id: must not be 0"};
  if (r.request_id == 0) return Error{"request_id: must not be 0"};
  if (r.teacher.size() > kMaxTeacherLength) {
    return Error{"teacher_id: longer than " + std::to_string(kMaxTeacherLength) + " characters"};
  }
  // Ids and revisions live in SQLite's signed 64-bit integers.
  constexpr auto kMaxStored = static_cast<std::uint64_t>(INT64_MAX);
  if (r.target_id > kMaxStored)
    return Error{"target_id: must be at most " + std::to_string(kMaxStored)};
  if (r.target_revision > kMaxStored) {
    return Error{"target_revision: must be at most " + std::to_string(kMaxStored)};
  }
  switch (r.op) {
    case ChangeOp::kAdd: {
      if (r.point != core::DecisionPoint::kAction &&
          r.point != core::DecisionPoint::kDribbleDirection) {
        return Error{"point: unknown decision point"};
      }
      if (auto valid = core::validate_state(r.state, config); !valid) {
        return Error{"state." + valid.error().message};
      }
      if (r.choice.action != core::Action::kShoot && r.choice.action != core::Action::kDribble) {
        return Error{"choice.action: unknown action"};
      }
      if (r.kind != core::CorrectionKind::kCorrection &&
          r.kind != core::CorrectionKind::kApproval) {
        return Error{"kind: unknown kind"};
      }
      if (r.point == core::DecisionPoint::kDribbleDirection &&
          (r.choice.slot < 0 || r.choice.slot >= config.slot_count)) {
        return Error{"choice.slot: " + std::to_string(r.choice.slot) + " is outside [0, " +
                     std::to_string(config.slot_count - 1) + "]"};
      }
      return ok_result();
    }
    case ChangeOp::kSupersede:
      if (r.target_id == 0) return Error{"target_id: must name a correction"};
      if (r.choice.action != core::Action::kShoot && r.choice.action != core::Action::kDribble) {
        return Error{"choice.action: unknown action"};
      }
      if (r.choice.slot < -1 || r.choice.slot >= config.slot_count) {
        return Error{"choice.slot: " + std::to_string(r.choice.slot) + " is outside [-1, " +
                     std::to_string(config.slot_count - 1) + "]"};
      }
      return ok_result();
    case ChangeOp::kRetract:
      if (r.target_id == 0) return Error{"target_id: must name a correction"};
      return ok_result();
    case ChangeOp::kRevert:
      return ok_result();
  }
  return Error{"op: unknown operation"};
}

void StoreOptions::validate() const {
  if (db_path.empty()) throw std::invalid_argument("db_path must not be empty");
  if (wal_checkpoint_pages < 1) throw std::invalid_argument("wal_checkpoint_pages must be >= 1");
  if (journal_size_limit_bytes < 0) {
    throw std::invalid_argument("journal_size_limit_bytes must not be negative");
  }
  decision.validate();
}

struct CorrectionStore::Impl {
  Db db;
  std::unique_ptr<Stmt> begin;
  std::unique_ptr<Stmt> commit;
  std::unique_ptr<Stmt> rollback;
  std::unique_ptr<Stmt> insert_version;
  std::unique_ptr<Stmt> insert_request;
  std::unique_ptr<Stmt> find_request;
  std::unique_ptr<Stmt> by_revision;
  std::unique_ptr<Stmt> insert_conflict;
  std::unique_ptr<Stmt> delete_conflicts;
  std::unique_ptr<Stmt> set_counter;
  int wal_pages = 0;  // pages in the WAL after the last commit (sqlite3_wal_hook)
};

CorrectionStore::CorrectionStore(StoreOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()), index_(options_.decision) {}

CorrectionStore::~CorrectionStore() {
  if (impl_) {
    impl_->begin.reset();
    impl_->commit.reset();
    impl_->rollback.reset();
    impl_->insert_version.reset();
    impl_->insert_request.reset();
    impl_->find_request.reset();
    impl_->by_revision.reset();
    impl_->insert_conflict.reset();
    impl_->delete_conflicts.reset();
    impl_->set_counter.reset();
  }
}

namespace {

// Whether `path` is to be a new database; an Error for a file that is not ours to open.
Result<bool> inspect_file(const StoreOptions& options) {
  const std::string& path = options.db_path;
  if (path == ":memory:") return true;
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  const auto parent = fs::path(path).parent_path();
  if (!exists) {
    if (options.read_only || !options.create_if_missing) {
      if (!parent.empty() && !fs::is_directory(parent, ec)) {
        return Error{path + ": no database exists here (the folder " + parent.string() +
                     " does not exist)"};
      }
      return Error{path + ": no database exists here (no such file)"};
    }
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
      if (!options.create_folder) {
        return Error{path + ": the folder " + parent.string() + " does not exist"};
      }
      fs::create_directories(parent, ec);
      if (ec) return Error{parent.string() + ": cannot create folder: " + ec.message()};
    }
    return true;
  }
  if (!fs::is_regular_file(path, ec)) return Error{path + ": not a regular file"};
  const auto size = fs::file_size(path, ec);
  if (ec) return Error{path + ": " + ec.message()};
  if (size == 0) {
    // SQLite would take an empty file for a new database; only a writer may make one.
    if (options.read_only || !options.create_if_missing) {
      return Error{path + ": empty file (0 bytes), not a corrections database"};
    }
    return true;
  }
  // Look at the header ourselves first: SQLite must not touch a foreign file.
  std::ifstream in(path, std::ios::binary);
  char header[16] = {};
  in.read(header, sizeof(header));
  if (in.gcount() != 16 || std::memcmp(header, "SQLite format 3\0", 16) != 0) {
    return Error{path + ": not an SQLite database (bad header); refusing to open it"};
  }
  return false;
}

Result<void> check_schema(const Db& db, const std::string& path) {
  auto app = pragma_int(db, "PRAGMA application_id");
  if (!app) return Error{path + ": cannot read: " + app.error().message};
  auto user_version = pragma_int(db, "PRAGMA user_version");
  if (!user_version) return Error{path + ": cannot read: " + user_version.error().message};
  if (app.value() != kApplicationId) {
    return Error{path + ": not a corrections store database (application_id " +
                 std::to_string(app.value()) + ", expected " + std::to_string(kApplicationId) +
                 "): another schema; refusing to change it"};
  }
  if (user_version.value() > kSchemaVersion) {
    return Error{path + ": schema version " + std::to_string(user_version.value()) +
                 " is newer than this program's " + std::to_string(kSchemaVersion)};
  }
  if (user_version.value() < 1) {
    return Error{path + ": unknown schema version " + std::to_string(user_version.value())};
  }
  return ok_result();
}

// Only reads until the file is known to be ours and sound.
Result<void> check_existing(const Db& db, const std::string& path) {
  if (auto schema = check_schema(db, path); !schema) return schema;
  try {
    Stmt check(db, "PRAGMA quick_check");
    std::string problems;
    while (check.step()) {
      const auto line = check.text(0);
      if (line != "ok") problems += (problems.empty() ? "" : "; ") + line;
    }
    if (!problems.empty()) return Error{path + ": corrupted: " + problems};
  } catch (const std::exception& e) {
    return Error{path + ": corrupted: " + e.what()};
  }
  return ok_result();
}

// A file: URI for `path` (SQLite's URI syntax: '?', '#' and '%' escaped).
std::string file_uri(const std::string& path, const char* query) {
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '?' || c == '#' || c == '%') {
      char buf[4];
      std::snprintf(buf, sizeof(buf), "%%%02X", static_cast<unsigned char>(c));
      uri += buf;
    } else {
      uri += c;
    }
  }
  return uri + "?" + query;
}

// Read-only, never writing: `mode=ro`. A WAL database read by a user who may not
// write its folder cannot make the -shm; when there is no -wal with data to miss,
// `immutable=1` reads the main file without any shared memory. With a non-empty -wal
// that we cannot share, we refuse rather than show stale data.
Result<void> open_file_read_only(Db& db, const std::string& path) {
  const int flags = SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX;
  if (auto opened = db.open(file_uri(path, "mode=ro"), flags); !opened) return opened.error();
  auto schema = check_schema(db, path);
  if (schema) return ok_result();
  db.close();
  std::error_code ec;
  const auto wal = fs::file_size(path + "-wal", ec);
  if (!ec && wal > 0) {
    return Error{schema.error().message + " (reading a WAL database needs " + path +
                 "-shm: run as a user who may write its folder, or while the store runs)"};
  }
  if (auto opened = db.open(file_uri(path, "immutable=1"), flags); !opened) return opened.error();
  return check_schema(db, path);
}

Result<void> create_schema(const Db& db, const std::string& path) {
  if (auto r = db.exec("BEGIN IMMEDIATE"); !r) return Error{path + ": " + r.error().message};
  auto created = create_schema_v1(db);
  if (created) created = db.exec(kMigrateV1ToV2);
  if (created) created = db.exec(kMigrateV2ToV3);
  if (created) created = db.exec(kMigrateV3ToV4);
  if (created) created = db.exec(kMigrateV4ToV5);
  if (created) created = db.exec(insert_store_uuid_sql());
  if (created) created = db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  if (created) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(now_ns()) ^
                        static_cast<std::uint64_t>(getpid()));
    const auto id = static_cast<std::uint32_t>(rng() % 0xFFFFFFFEULL) + 1;
    created = db.exec("INSERT INTO meta VALUES('store_id', '" + std::to_string(id) +
                      "'), ('created_ns', '" + std::to_string(now_ns()) + "')");
  }
  for (const char* key : kCounterKeys) {
    if (created) created = db.exec(std::string("INSERT INTO meta VALUES('") + key + "', 0)");
  }
  if (created) created = db.exec("COMMIT");
  if (!created) {
    (void)db.exec("ROLLBACK");
    return Error{path + ": cannot create schema: " + created.error().message};
  }
  return ok_result();
}

// The tables of a migration; the counters and conflict pairs of schema 3 are filled
// in by CorrectionStore::open in the same transaction, once the rows are loaded.
Result<bool> begin_migration(const Db& db, const std::string& path) {
  auto version = pragma_int(db, "PRAGMA user_version");
  if (!version) return Error{path + ": " + version.error().message};
  if (version.value() >= kSchemaVersion) return false;
  if (auto r = db.exec("BEGIN IMMEDIATE"); !r) return Error{path + ": " + r.error().message};
  auto migrated = version.value() < 2 ? db.exec(kMigrateV1ToV2) : ok_result();
  if (migrated && version.value() < 3) migrated = db.exec(kMigrateV2ToV3);
  if (migrated && version.value() < 4) migrated = db.exec(kMigrateV3ToV4);
  if (migrated && version.value() < 5) migrated = db.exec(kMigrateV4ToV5);
  if (migrated) migrated = db.exec(insert_store_uuid_sql());
  if (!migrated) {
    (void)db.exec("ROLLBACK");
    return Error{path + ": migration from schema " + std::to_string(version.value()) +
                 " failed: " + migrated.error().message};
  }
  return true;
}

int on_wal_commit(void* pages, sqlite3* /*db*/, const char* /*name*/, int wal_pages) {
  *static_cast<int*>(pages) = wal_pages;
  return SQLITE_OK;
}

}  // namespace

Result<void> CorrectionStore::prepare_statements() {
  auto& impl = *impl_;
  const Db& db = impl.db;
  try {
    impl.by_revision = std::make_unique<Stmt>(
        db,
        (std::string("SELECT ") + kVersionColumns + " FROM versions WHERE revision = ?1").c_str());
    if (options_.read_only) return ok_result();
    impl.begin = std::make_unique<Stmt>(db, "BEGIN IMMEDIATE");
    impl.commit = std::make_unique<Stmt>(db, "COMMIT");
    impl.rollback = std::make_unique<Stmt>(db, "ROLLBACK");
    impl.insert_version = std::make_unique<Stmt>(
        db, (std::string("INSERT INTO versions(") + kVersionColumns +
             ") VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18)")
                .c_str());
    impl.insert_request = std::make_unique<Stmt>(
        db,
        "INSERT INTO requests(client_id, request_id, revision, correction_id, conflicts, "
        "incarnation) VALUES(?1,?2,?3,?4,?5,?6)");
    impl.find_request = std::make_unique<Stmt>(
        db,
        "SELECT revision, correction_id, conflicts FROM requests WHERE incarnation = ?3 AND "
        "client_id = ?1 AND request_id = ?2");
    impl.insert_conflict =
        std::make_unique<Stmt>(db, "INSERT OR IGNORE INTO conflicts(low, high) VALUES(?1, ?2)");
    impl.delete_conflicts =
        std::make_unique<Stmt>(db, "DELETE FROM conflicts WHERE low = ?1 OR high = ?1");
    impl.set_counter = std::make_unique<Stmt>(db, "UPDATE meta SET value = ?2 WHERE key = ?1");
  } catch (const std::exception& e) {
    return Error{options_.db_path + ": " + e.what()};
  }
  return ok_result();
}

Result<std::unique_ptr<CorrectionStore>> CorrectionStore::open(const StoreOptions& options) {
  try {
    options.validate();
  } catch (const std::exception& e) {
    return Error{std::string("store options: ") + e.what()};
  }
  const std::string& path = options.db_path;
  auto inspected = inspect_file(options);
  if (!inspected) return inspected.error();
  const bool fresh = inspected.value();
  std::unique_ptr<CorrectionStore> store(new CorrectionStore(options));
  if (options.read_only) {
    if (auto opened = store->open_read_only(); !opened) return opened.error();
    return store;
  }
  Db& db = store->impl_->db;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX | (fresh ? SQLITE_OPEN_CREATE : 0);
  if (auto opened = db.open(path, flags); !opened) return opened.error();
  if (!fresh) {
    if (auto checked = check_existing(db, path); !checked) return checked.error();
  }
  for (const std::string& pragma :
       {std::string("PRAGMA journal_mode=WAL"), std::string("PRAGMA synchronous=FULL"),
        "PRAGMA journal_size_limit=" + std::to_string(options.journal_size_limit_bytes),
        std::string("PRAGMA wal_autocheckpoint=0")}) {
    if (auto r = db.exec(pragma); !r) return Error{path + ": " + r.error().message};
  }
  sqlite3_wal_hook(db.raw(), on_wal_commit, &store->impl_->wal_pages);
  if (fresh) {
    if (auto schema = create_schema(db, path); !schema) return schema.error();
  }
  auto migrating = fresh ? Result<bool>(false) : begin_migration(db, path);
  if (!migrating) return migrating.error();
  if (auto prepared = store->prepare_statements(); !prepared) return prepared.error();
  if (auto loaded = store->load(); !loaded) {
    if (migrating.value()) (void)db.exec("ROLLBACK");
    return Error{path + ": " + loaded.error().message};
  }
  if (migrating.value()) {
    if (auto done = store->finish_migration(); !done) {
      (void)db.exec("ROLLBACK");
      return Error{path + ": migration to schema " + std::to_string(kSchemaVersion) +
                   " failed: " + done.error().message};
    }
  }
  return store;
}

Result<void> CorrectionStore::open_read_only() {
  const std::string& path = options_.db_path;
  if (auto opened = open_file_read_only(impl_->db, path); !opened) return opened.error();
  auto version = pragma_int(impl_->db, "PRAGMA user_version");
  if (!version) return Error{path + ": " + version.error().message};
  if (version.value() < kSchemaVersion) {
    return Error{path + ": schema version " + std::to_string(version.value()) +
                 " is older than this program's " + std::to_string(kSchemaVersion) +
                 "; the store migrates it when it next starts (or run any write command)"};
  }
  if (auto prepared = prepare_statements(); !prepared) return prepared.error();
  try {
    Stmt id(impl_->db, "SELECT value FROM meta WHERE key = 'store_id'");
    if (id.step()) store_id_ = static_cast<std::uint32_t>(std::stoul(id.text(0)));
    Stmt uuid(impl_->db, "SELECT value FROM meta WHERE key = 'store_uuid'");
    if (uuid.step()) store_uuid_ = std::stoull(uuid.text(0));
    Stmt max(impl_->db, "SELECT COALESCE(MAX(revision), 0) FROM versions");
    if (max.step()) revision_ = max.u64(0);
  } catch (const std::exception& e) {
    return Error{path + ": cannot read: " + e.what()};
  }
  if (auto counters = load_counters(); !counters)
    return Error{path + ": " + counters.error().message};
  return ok_result();
}

Result<void> CorrectionStore::load_counters() {
  try {
    StoreCounters read;
    const auto fields = counter_fields(read);
    for (std::size_t i = 0; i < kCounterKeys.size(); ++i) {
      Stmt s(impl_->db, "SELECT CAST(value AS INTEGER) FROM meta WHERE key = ?1");
      s.bind(1, std::string(kCounterKeys[i]));
      if (!s.step()) return Error{std::string("meta has no ") + kCounterKeys[i]};
      *fields[i] = s.u64(0);
    }
    counters_ = read;
  } catch (const std::exception& e) {
    return Error{std::string("cannot read the counters: ") + e.what()};
  }
  return ok_result();
}

// Schema 3's derived data, from the rows just loaded: the counters and the conflicting
// pairs of the live set. Still inside the migration's transaction.
Result<void> CorrectionStore::finish_migration() {
  const Db& db = impl_->db;
  try {
    for (const char* key : kCounterKeys) {
      if (auto r = db.exec(std::string("INSERT OR REPLACE INTO meta VALUES('") + key + "', 0)");
          !r) {
        return r;
      }
    }
    Stmt requests(db, "SELECT COUNT(*) FROM requests");
    if (requests.step()) counters_.requests = requests.u64(0);
    std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
    each_newest_after(0, [&](const core::Correction& c) {
      if (!c.live || is_approval(c)) return;
      for (auto other : index_.conflicts(c.point, c.state, c.choice, c.id)) {
        pairs.insert({std::min(c.id, other), std::max(c.id, other)});
      }
    });
    for (const auto& [low, high] : pairs) {
      impl_->insert_conflict->reset().bind_u(1, low).bind_u(2, high).step();
    }
    counters_.conflict_pairs = pairs.size();
    write_counters(counters_);
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  if (auto r = db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion)); !r) return r;
  return db.exec("COMMIT");
}

CorrectionStore::Head CorrectionStore::head_of(const core::Correction& c) {
  Head h;
  h.revision = c.revision;
  h.version = c.version;
  h.slot = static_cast<std::int16_t>(c.choice.slot);
  h.point = static_cast<std::uint8_t>(c.point);
  h.live_action = static_cast<std::uint8_t>((c.live ? 1 : 0) |
                                            (c.choice.action == core::Action::kDribble ? 2 : 0) |
                                            (is_approval(c) ? 4 : 0));
  return h;
}

const CorrectionStore::Head* CorrectionStore::head(std::uint64_t id) const {
  if (id == 0 || id > heads_.size() || heads_[id - 1].revision == 0) return nullptr;
  return &heads_[id - 1];
}

void CorrectionStore::set_head(const core::Correction& c) {
  if (c.id > heads_.size()) heads_.resize(c.id);
  heads_[c.id - 1] = head_of(c);
}

Result<void> CorrectionStore::load() {
  const Db& db = impl_->db;
  try {
    {
      Stmt s(db, "SELECT value FROM meta WHERE key = 'store_id'");
      if (s.step()) store_id_ = static_cast<std::uint32_t>(std::stoul(s.text(0)));
    }
    {
      Stmt s(db, "SELECT value FROM meta WHERE key = 'store_uuid'");
      if (s.step()) store_uuid_ = std::stoull(s.text(0));
    }
    Stmt s(db,
           (std::string("SELECT ") + kVersionColumns + " FROM versions ORDER BY revision").c_str());
    std::uint64_t expected = 1;
    while (s.step()) {
      auto c = read_version(s, options_.decision);
      if (!c) return c.error();
      auto& correction = c.value();
      if (correction.revision != expected) {
        return Error{"revision " + std::to_string(expected) + " is missing (found " +
                     std::to_string(correction.revision) + ")"};
      }
      // Each id starts with its own revision, so no id can be above the revision.
      if (correction.id == 0 || correction.id > expected) {
        return Error{"revision " + std::to_string(expected) + ": correction id " +
                     std::to_string(correction.id) + " is out of range"};
      }
      ++expected;
      const Head* h = head(correction.id);
      if (h != nullptr && ((h->live_action & 4) != 0) != is_approval(correction)) {
        return Error{"correction " + std::to_string(correction.id) + ": revision " +
                     std::to_string(correction.revision) + " changes its kind"};
      }
      const std::uint32_t want = h == nullptr ? 1 : h->version + 1;
      if (correction.version != want) {
        return Error{"correction " + std::to_string(correction.id) + ": version " +
                     std::to_string(correction.version) + " follows version " +
                     std::to_string(want - 1)};
      }
      next_id_ = std::max(next_id_, correction.id + 1);
      set_head(correction);
      if (correction.live && !is_approval(correction)) {
        index_.upsert(correction);
      } else {
        index_.erase(correction.id);
      }
    }
    revision_ = expected - 1;
    heads_.shrink_to_fit();
  } catch (const std::exception& e) {
    return Error{std::string("cannot load: ") + e.what()};
  }
  return load_checked_counters();
}

// The counters of meta, checked against the rows just loaded (they are written in the
// same transaction as the rows, so a difference is damage, not a crash).
Result<void> CorrectionStore::load_checked_counters() {
  StoreCounters seen;
  for (const auto& h : heads_) {
    if (h.revision == 0) continue;
    if ((h.live_action & 4) != 0) {
      ++seen.approvals;
      seen.live_approvals += h.live_action & 1;
      continue;
    }
    ++seen.corrections;
    if ((h.live_action & 1) != 0) {
      (h.point == static_cast<std::uint8_t>(core::DecisionPoint::kAction) ? seen.live_action
                                                                          : seen.live_dribble) += 1;
    }
  }
  auto version = pragma_int(impl_->db, "PRAGMA user_version");
  if (version && version.value() < kSchemaVersion) {
    counters_ = seen;  // migrating: finish_migration() adds the rest
    return ok_result();
  }
  if (auto read = load_counters(); !read) return read;
  if (counters_.corrections != seen.corrections || counters_.live_action != seen.live_action ||
      counters_.live_dribble != seen.live_dribble || counters_.approvals != seen.approvals ||
      counters_.live_approvals != seen.live_approvals) {
    return Error{"the counters in meta (" + std::to_string(counters_.corrections) +
                 " corrections, " + std::to_string(live_count()) + " live, " +
                 std::to_string(counters_.approvals) + " approvals, " +
                 std::to_string(counters_.live_approvals) + " live) disagree with the rows (" +
                 std::to_string(seen.corrections) + ", " +
                 std::to_string(seen.live_action + seen.live_dribble) + ", " +
                 std::to_string(seen.approvals) + ", " + std::to_string(seen.live_approvals) + ")"};
  }
  return ok_result();
}

// The state of one commit() call: changes of this batch, seen by later requests of
// the same batch, and published only once the transaction is durable.
struct CorrectionStore::Batch {
  explicit Batch(const CorrectionStore& store)
      : revision(store.revision_), next_id(store.next_id_), counters(store.counters_) {}
  std::unordered_map<std::uint64_t, core::Correction> overlay;
  logic::BatchRequests requests;
  std::uint64_t revision;
  std::uint64_t next_id;
  StoreCounters counters;
  bool wrote = false;
  // Each correction the batch changed in the index, with its live version before the
  // batch (none: it was not in the index), in the order first changed.
  std::vector<std::pair<std::uint64_t, std::optional<core::Correction>>> index_before;
};

std::optional<core::Correction> CorrectionStore::read_revision(std::uint64_t revision) const {
  auto& s = impl_->by_revision->reset().bind_u(1, revision);
  if (!s.step()) return std::nullopt;
  auto c = read_version(s, options_.decision);
  s.reset();  // an active statement would hold its read snapshot (and block checkpoints)
  if (!c) throw std::runtime_error(c.error().message);
  return std::move(c).value();
}

std::optional<core::Correction> CorrectionStore::newest_in(const Batch& batch,
                                                           std::uint64_t id) const {
  if (auto it = batch.overlay.find(id); it != batch.overlay.end()) return it->second;
  if (const Head* h = head(id)) return read_revision(h->revision);
  return std::nullopt;
}

namespace {

bool head_live(std::uint8_t live_action) { return (live_action & 1) != 0; }

core::Choice head_choice(std::uint8_t live_action, std::int16_t slot) {
  return core::Choice{(live_action & 2) != 0 ? core::Action::kDribble : core::Action::kShoot, slot};
}

}  // namespace

std::vector<std::uint64_t> CorrectionStore::live_conflicts(const core::Correction& c) const {
  // The index holds the live set as this batch has changed it so far (stage_in_index),
  // so its answer is the live conflicts, ascending.
  return index_.conflicts(c.point, c.state, c.choice, c.id);
}

void CorrectionStore::stage_in_index(Batch& batch, const core::Correction& v,
                                     const std::optional<core::Correction>& before) {
  if (is_approval(v)) return;  // the conflict index holds corrections only
  // First changed in this batch: `before` is the committed version, in the index if live.
  if (batch.overlay.find(v.id) == batch.overlay.end()) {
    batch.index_before.emplace_back(
        v.id, before && before->live ? before : std::optional<core::Correction>{});
  }
  if (v.live) {
    index_.upsert(v);
  } else {
    index_.erase(v.id);
  }
}

void CorrectionStore::undo_index(Batch& batch) {
  for (auto it = batch.index_before.rbegin(); it != batch.index_before.rend(); ++it) {
    index_.erase(it->first);
    if (it->second) index_.upsert(*it->second);
  }
  batch.index_before.clear();
}

namespace {

// Who made a request: its incarnation, or (an incarnation-less, older client) its
// client id under incarnation 0.
std::pair<std::uint64_t, std::uint32_t> requester_of(const ChangeRequest& r) {
  return {r.incarnation, r.incarnation != 0 ? 0U : r.client_id};
}

}  // namespace

bool CorrectionStore::answer_duplicate(Batch& batch, const ChangeRequest& r, std::size_t i,
                                       std::vector<ChangeOutcome>& outcomes) const {
  ChangeOutcome& out = outcomes[i];
  if (batch.requests.answer_repeat(r, i, outcomes)) return true;
  // The requests table is the record (a B-tree probe); nothing of it is kept in memory.
  auto& find = impl_->find_request->reset()
                   .bind(1, static_cast<std::int64_t>(requester_of(r).second))
                   .bind_u(2, r.request_id)
                   .bind_u(3, r.incarnation);
  if (find.step()) {
    out.status = ChangeOutcome::Status::kDuplicate;
    out.revision = find.u64(0);
    out.correction_id = find.u64(1);
    out.conflicts = decode_ids(find.text(2));
    find.reset();
    return true;
  }
  return false;
}

std::unordered_map<std::uint64_t, core::Correction> CorrectionStore::live_set_at(
    std::uint64_t revision) const {
  std::unordered_map<std::uint64_t, core::Correction> then;
  Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns + kNewestAsOf).c_str());
  s.bind_u(1, revision);
  while (s.step()) {
    auto c = read_version(s, options_.decision);
    if (!c) throw std::runtime_error(c.error().message);
    if (c.value().live) then[c.value().id] = std::move(c).value();
  }
  return then;
}

// The change logic's view of this store as the batch has changed it (change_logic.hpp):
// the in-memory heads, the batch's overlay, and the rows read when needed.
struct CorrectionStore::View final : logic::BatchView {
  View(const CorrectionStore& s, Batch& b) : store(s), batch(b) {}
  [[nodiscard]] const core::DecisionConfig& config() const override {
    return store.options_.decision;
  }
  [[nodiscard]] std::uint64_t revision() const override { return batch.revision; }
  [[nodiscard]] std::uint64_t next_id() const override { return batch.next_id; }
  std::uint64_t take_id() override { return batch.next_id++; }
  [[nodiscard]] std::optional<core::Correction> newest(std::uint64_t id) const override {
    return store.newest_in(batch, id);
  }
  [[nodiscard]] std::optional<std::pair<bool, core::Choice>> live_choice(
      std::uint64_t id) const override {
    if (auto it = batch.overlay.find(id); it != batch.overlay.end()) {
      return std::pair{it->second.live, it->second.choice};
    }
    if (const Head* h = store.head(id)) {
      return std::pair{head_live(h->live_action), head_choice(h->live_action, h->slot)};
    }
    return std::nullopt;
  }
  [[nodiscard]] std::unordered_map<std::uint64_t, core::Correction> live_set_at(
      std::uint64_t revision) const override {
    return store.live_set_at(revision);
  }
  const CorrectionStore& store;
  Batch& batch;
};

// Keeps the conflicts table and the counters true for version `v`, written in this
// batch: the pairs of its previous live version go, those of a live `v` come.
std::vector<std::uint64_t> CorrectionStore::record_conflicts(
    Batch& batch, const core::Correction& v, const std::optional<core::Correction>& before) {
  auto& n = batch.counters;
  logic::count_version(n, before ? &*before : nullptr, v);
  if (is_approval(v)) return {};  // the conflict index holds corrections only
  if (before && before->live) {
    impl_->delete_conflicts->reset().bind_u(1, v.id).step();
    n.conflict_pairs -= static_cast<std::uint64_t>(sqlite3_changes(impl_->db.raw()));
  }
  if (!v.live) return {};
  auto conflicts = live_conflicts(v);
  for (auto other : conflicts) {
    impl_->insert_conflict->reset()
        .bind_u(1, std::min(v.id, other))
        .bind_u(2, std::max(v.id, other))
        .step();
    n.conflict_pairs += static_cast<std::uint64_t>(sqlite3_changes(impl_->db.raw()));
  }
  return conflicts;
}

void CorrectionStore::write(Batch& batch, const ChangeRequest& r,
                            std::vector<core::Correction> versions, ChangeOutcome& out) {
  std::vector<std::uint64_t> conflicts;
  for (auto& v : versions) {
    v.revision = ++batch.revision;
    bind_version(*impl_->insert_version, v, r.op);
    impl_->insert_version->step();
    const auto before = newest_in(batch, v.id);  // read once, for both
    conflicts = record_conflicts(batch, v, before);
    stage_in_index(batch, v, before);
    batch.overlay[v.id] = v;
  }
  logic::committed(out, r, batch.revision, std::move(versions), std::move(conflicts));
  impl_->insert_request->reset()
      .bind(1, static_cast<std::int64_t>(requester_of(r).second))
      .bind_u(2, r.request_id)
      .bind_u(3, out.revision)
      .bind_u(4, out.correction_id)
      .bind(5, encode_ids(out.conflicts))
      .bind_u(6, r.incarnation);
  impl_->insert_request->step();
  ++batch.counters.requests;
  batch.wrote = true;
}

void CorrectionStore::write_counters(const StoreCounters& counters) {
  StoreCounters copy = counters;
  const auto fields = counter_fields(copy);
  for (std::size_t i = 0; i < kCounterKeys.size(); ++i) {
    impl_->set_counter->reset()
        .bind(1, std::string(kCounterKeys[i]))
        .bind(2, static_cast<std::int64_t>(*fields[i]))
        .step();
  }
}

void CorrectionStore::apply(Batch& batch, const std::vector<ChangeRequest>& requests, std::size_t i,
                            std::vector<ChangeOutcome>& outcomes) {
  const ChangeRequest& r = requests[i];
  ChangeOutcome& out = outcomes[i];
  if (answer_duplicate(batch, r, i, outcomes)) return;
  View view(*this, batch);
  auto versions = logic::versions_for(r, view, now_ns(), out.reason);
  if (!out.reason.empty()) {
    out.status = ChangeOutcome::Status::kRejected;
    return;
  }
  write(batch, r, std::move(versions), out);
}

// Nothing of a failed transaction stands: every request of the batch, whatever it
// would have been answered, is to be sent again (the same request id).
void CorrectionStore::roll_back(const std::string& reason, std::vector<ChangeOutcome>& outcomes) {
  if (impl_->rollback) {
    impl_->rollback->reset();
    try {
      impl_->rollback->step();
    } catch (const std::exception&) {
      // Already rolled back by SQLite (e.g. after an I/O error), or never begun.
    }
  }
  for (auto& out : outcomes) {
    out = ChangeOutcome{};
    out.status = ChangeOutcome::Status::kRetryLater;
    out.reason = "retry later: " + reason;
  }
}

void CorrectionStore::make_visible(const Batch& batch,
                                   const std::vector<ChangeRequest>& /*requests*/,
                                   const std::vector<ChangeOutcome>& /*outcomes*/) {
  revision_ = batch.revision;
  next_id_ = batch.next_id;
  counters_ = batch.counters;
  // The index already has the batch (stage_in_index).
  for (const auto& [id, c] : batch.overlay) set_head(c);
}

Result<void> CorrectionStore::check_disk_space(std::size_t requests) const {
  if (options_.db_path == ":memory:") return ok_result();
  auto folder = fs::path(options_.db_path).parent_path();
  if (folder.empty()) folder = ".";
  struct statvfs fsinfo {};
  if (statvfs(folder.c_str(), &fsinfo) != 0) {
    return Error{folder.string() + ": statvfs: " + std::strerror(errno)};
  }
  const auto free_bytes = static_cast<std::uint64_t>(fsinfo.f_bavail) * fsinfo.f_frsize;
  std::error_code ec;
  const auto wal = fs::file_size(options_.db_path + "-wal", ec);
  // A checkpoint may grow the main file by what the WAL holds; a batch writes about
  // kBytesPerRequest per request into the WAL (docs/store.md, "Disk use").
  const std::uint64_t need = options_.disk_reserve_bytes + (ec ? 0 : wal) + kBytesPerBatch +
                             static_cast<std::uint64_t>(requests) * kBytesPerRequest;
  if (free_bytes < need) {
    return Error{"disk nearly full: " + std::to_string(free_bytes) + " bytes free, need " +
                 std::to_string(need) + " (reserve " + std::to_string(options_.disk_reserve_bytes) +
                 ")"};
  }
  return ok_result();
}

// The WAL counts against the free space (a checkpoint may copy all of it into the
// file), so a WAL that only grows made the check refuse with the disk half used
// (issue 26: 46 corrections on a 2 MB tmpfs with 600 KB of filler, until a restart).
// A full checkpoint folds it into the file and truncates it; then look again.
Result<void> CorrectionStore::make_room(std::size_t requests) {
  auto space = check_disk_space(requests);
  if (space) return space;
  std::error_code ec;
  const auto wal = fs::file_size(options_.db_path + "-wal", ec);
  if (ec || wal == 0) return space;
  if (auto folded = checkpoint(std::chrono::milliseconds(200)); !folded) {
    return Error{space.error().message +
                 "; the checkpoint to make room failed: " + folded.error().message};
  }
  return check_disk_space(requests);
}

void CorrectionStore::checkpoint_if_large() {
  if (impl_->wal_pages < options_.wal_checkpoint_pages) return;
  int log = 0;
  int done = 0;
  const int rc =
      sqlite3_wal_checkpoint_v2(impl_->db.raw(), nullptr, SQLITE_CHECKPOINT_PASSIVE, &log, &done);
  // A PASSIVE checkpoint that could not finish (a reader) is retried after the next
  // commit; an error is the next commit's to report.
  if (rc == SQLITE_OK && log == done) impl_->wal_pages = 0;
}

std::vector<ChangeOutcome> CorrectionStore::commit(const std::vector<ChangeRequest>& requests) {
  std::vector<ChangeOutcome> outcomes(requests.size());
  if (options_.read_only) {
    roll_back(options_.db_path + " is open read-only", outcomes);
    return outcomes;
  }
  if (auto space = make_room(requests.size()); !space) {
    roll_back(space.error().message, outcomes);
    return outcomes;
  }
  Batch batch(*this);
  try {
    impl_->begin->reset();
    impl_->begin->step();
    for (std::size_t i = 0; i < requests.size(); ++i) apply(batch, requests, i, outcomes);
    if (batch.wrote) write_counters(batch.counters);
    impl_->commit->reset();
    impl_->commit->step();
  } catch (const std::exception& e) {
    undo_index(batch);
    roll_back(std::string("storage error: ") + e.what(), outcomes);
    return outcomes;
  }
  // Durable: make it visible.
  if (batch.wrote) make_visible(batch, requests, outcomes);
  checkpoint_if_large();
  return outcomes;
}

void CorrectionStore::each_newest_after(std::uint64_t after_revision,
                                        const std::function<void(const core::Correction&)>& visit,
                                        std::size_t limit) const {
  Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns +
                     " FROM versions v WHERE v.revision > ?1 AND NOT EXISTS (SELECT 1 FROM "
                     "versions w WHERE w.correction_id = v.correction_id AND w.revision > "
                     "v.revision) ORDER BY v.revision")
                        .c_str());
  s.bind_u(1, after_revision);
  std::size_t visited = 0;
  while ((limit == 0 || visited < limit) && s.step()) {
    auto c = read_version(s, options_.decision);
    if (!c) throw std::runtime_error(c.error().message);
    visit(c.value());
    ++visited;
  }
}

std::vector<core::Correction> CorrectionStore::newest_after(std::uint64_t after_revision,
                                                            std::size_t limit) const {
  std::vector<core::Correction> out;
  each_newest_after(
      after_revision, [&](const core::Correction& c) { out.push_back(c); }, limit);
  return out;
}

Result<std::vector<core::Correction>> CorrectionStore::live_at(
    std::optional<std::uint64_t> revision, std::size_t limit) const {
  std::vector<core::Correction> out;
  try {
    // Walks versions_by_correction in id order, so a limit stops early.
    Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns +
                       " FROM versions v INDEXED BY versions_by_correction WHERE v.live = 1 AND "
                       "v.revision = (SELECT MAX(w.revision) FROM versions w WHERE "
                       "w.correction_id = v.correction_id AND w.revision <= ?1) "
                       "ORDER BY v.correction_id LIMIT ?2")
                          .c_str());
    s.bind_u(1, revision ? std::min(*revision, revision_) : revision_);
    s.bind(2, limit == 0 ? std::int64_t{-1} : static_cast<std::int64_t>(limit));
    while (s.step()) {
      auto c = read_version(s, options_.decision);
      if (!c) return c.error();
      out.push_back(std::move(c).value());
    }
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  return out;
}

Result<std::vector<std::pair<std::uint64_t, std::uint64_t>>> CorrectionStore::live_conflict_pairs(
    const std::vector<std::uint64_t>& ids) const {
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  try {
    if (ids.empty()) {
      Stmt all(impl_->db, "SELECT low, high FROM conflicts ORDER BY low, high");
      while (all.step()) pairs.insert({all.u64(0), all.u64(1)});
    } else {
      Stmt of(impl_->db,
              "SELECT low, high FROM conflicts WHERE low = ?1 UNION SELECT low, high FROM "
              "conflicts WHERE high = ?1");
      for (auto id : ids) {
        of.reset().bind_u(1, id);
        while (of.step()) pairs.insert({of.u64(0), of.u64(1)});
      }
    }
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  return std::vector<std::pair<std::uint64_t, std::uint64_t>>(pairs.begin(), pairs.end());
}

Result<std::vector<core::Correction>> CorrectionStore::history(std::uint64_t id) const {
  std::vector<core::Correction> out;
  try {
    Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns +
                       " FROM versions WHERE correction_id = ?1 ORDER BY revision")
                          .c_str());
    s.bind_u(1, id);
    while (s.step()) {
      auto c = read_version(s, options_.decision);
      if (!c) return c.error();
      out.push_back(std::move(c).value());
    }
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  if (out.empty()) return Error{"no correction " + std::to_string(id)};
  return out;
}

Result<std::vector<DiffEntry>> CorrectionStore::diff(std::uint64_t from, std::uint64_t to) const {
  if (from > revision_ || to > revision_) {
    return Error{"revision out of range: the store is at revision " + std::to_string(revision_)};
  }
  auto before = live_at(from);
  if (!before) return before.error();
  auto after = live_at(to);
  if (!after) return after.error();
  std::map<std::uint64_t, DiffEntry> entries;
  for (auto& c : before.value()) entries[c.id].before = c;
  for (auto& c : after.value()) entries[c.id].after = c;
  std::vector<DiffEntry> out;
  for (auto& [id, e] : entries) {
    e.id = id;
    if (e.before && e.after && e.before->version == e.after->version) continue;
    if (e.before && e.after && e.before->choice == e.after->choice) continue;
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<std::pair<std::uint64_t, std::uint64_t>> CorrectionStore::conflict_pairs(
    const std::vector<core::Correction>& corrections) const {
  ConflictIndex index(options_.decision);
  for (const auto& c : corrections) {
    if (c.live && !is_approval(c)) index.upsert(c);
  }
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  for (const auto& c : corrections) {
    if (!c.live || is_approval(c)) continue;
    for (auto other : index.conflicts(c.point, c.state, c.choice, c.id)) {
      pairs.insert({std::min(c.id, other), std::max(c.id, other)});
    }
  }
  return {pairs.begin(), pairs.end()};
}

StoreStats CorrectionStore::stats() const {
  StoreStats s;
  s.revision = revision_;
  s.corrections = counters_.corrections;
  s.approvals = counters_.approvals;
  s.live_approvals = counters_.live_approvals;
  s.live_action = counters_.live_action;
  s.live_dribble = counters_.live_dribble;
  s.live = counters_.live_action + counters_.live_dribble;
  s.retracted = s.corrections - s.live;
  s.requests = counters_.requests;
  s.conflict_pairs = counters_.conflict_pairs;
  s.schema_version = kSchemaVersion;
  s.store_id = store_id_;
  s.store_uuid = store_uuid_;
  std::error_code ec;
  s.file_bytes = fs::file_size(options_.db_path, ec);
  const auto wal = fs::file_size(options_.db_path + "-wal", ec);
  s.wal_bytes = ec ? 0 : wal;
  return s;
}

// The counters in meta against the rows (schema 3 writes both in one transaction).
void CorrectionStore::check_counters(std::vector<std::string>& problems) const {
  Stmt newest(impl_->db,
              "SELECT COALESCE(SUM(kind = 0), 0), COALESCE(SUM(kind = 0 AND live = 1 AND point = "
              "0), 0), COALESCE(SUM(kind = 0 AND live = 1 AND point = 1), 0), COALESCE(SUM(kind "
              "= 1), 0), COALESCE(SUM(kind = 1 AND live = 1), 0) FROM versions v WHERE NOT "
              "EXISTS (SELECT 1 FROM versions w WHERE w.correction_id = v.correction_id AND "
              "w.revision > v.revision)");
  Stmt requests(impl_->db, "SELECT COUNT(*) FROM requests");
  Stmt pairs(impl_->db, "SELECT COUNT(*) FROM conflicts");
  if (!newest.step() || !requests.step() || !pairs.step()) return;
  const StoreCounters rows{newest.u64(0), newest.u64(1), newest.u64(2), requests.u64(0),
                           pairs.u64(0),  newest.u64(3), newest.u64(4)};
  if (!(rows == counters_)) {
    problems.push_back(
        "the counters in meta (" + std::to_string(counters_.corrections) + " corrections, " +
        std::to_string(counters_.live_action) + "+" + std::to_string(counters_.live_dribble) +
        " live, " + std::to_string(counters_.requests) + " requests, " +
        std::to_string(counters_.conflict_pairs) + " conflict pairs, " +
        std::to_string(counters_.approvals) + " approvals, " +
        std::to_string(counters_.live_approvals) + " live) disagree with the rows (" +
        std::to_string(rows.corrections) + ", " + std::to_string(rows.live_action) + "+" +
        std::to_string(rows.live_dribble) + ", " + std::to_string(rows.requests) + ", " +
        std::to_string(rows.conflict_pairs) + ", " + std::to_string(rows.approvals) + ", " +
        std::to_string(rows.live_approvals) + ")");
  }
}

std::vector<std::string> CorrectionStore::check() const {
  std::vector<std::string> problems;
  try {
    Stmt s(impl_->db, "PRAGMA integrity_check");
    while (s.step()) {
      if (s.text(0) != "ok") problems.push_back("integrity: " + s.text(0));
    }
    Stmt count(
        impl_->db,
        "SELECT COUNT(*), COALESCE(MIN(revision), 0), COALESCE(MAX(revision), 0) FROM versions");
    if (count.step() && count.i64(0) > 0 && (count.i64(1) != 1 || count.i64(2) != count.i64(0))) {
      problems.push_back("revisions are not contiguous from 1: " + std::to_string(count.i64(0)) +
                         " rows in [" + std::to_string(count.i64(1)) + ", " +
                         std::to_string(count.i64(2)) + "]");
    }
    Stmt versions(impl_->db,
                  "SELECT correction_id, COUNT(*), MAX(version) FROM versions GROUP BY "
                  "correction_id HAVING COUNT(*) != MAX(version) OR MIN(version) != 1");
    while (versions.step()) {
      problems.push_back("correction " + std::to_string(versions.u64(0)) +
                         ": versions are not 1.." + std::to_string(versions.i64(1)));
    }
    Stmt orphans(impl_->db,
                 "SELECT client_id, request_id FROM requests r WHERE NOT EXISTS (SELECT 1 FROM "
                 "versions v WHERE v.revision = r.revision)");
    while (orphans.step()) {
      problems.push_back("request " + std::to_string(orphans.u64(0)) + "/" +
                         std::to_string(orphans.u64(1)) + " points at a missing revision");
    }
    Stmt kinds(impl_->db,
               "SELECT correction_id FROM versions GROUP BY correction_id HAVING MIN(kind) != "
               "MAX(kind)");
    while (kinds.step()) {
      problems.push_back("correction " + std::to_string(kinds.u64(0)) +
                         ": its versions are of more than one kind (correction and approval)");
    }
    check_counters(problems);
    Stmt all(impl_->db, (std::string("SELECT ") + kVersionColumns + " FROM versions").c_str());
    while (all.step()) {
      if (auto c = read_version(all, options_.decision); !c) problems.push_back(c.error().message);
    }
  } catch (const std::exception& e) {
    problems.push_back(e.what());
  }
  return problems;
}

Result<void> CorrectionStore::checkpoint(std::chrono::milliseconds busy_wait) {
  if (options_.read_only) return ok_result();
  int log = 0;
  int done = 0;
  sqlite3_busy_timeout(impl_->db.raw(), static_cast<int>(busy_wait.count()));
  const int rc =
      sqlite3_wal_checkpoint_v2(impl_->db.raw(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, &log, &done);
  sqlite3_busy_timeout(impl_->db.raw(), 5000);
  if (rc != SQLITE_OK) {
    // Say what is where (issue 26: a read-only file with empty leftover side files was
    // reported as "the committed data is still in c.db-wal" though nothing was).
    std::error_code ec;
    const auto wal = fs::file_size(options_.db_path + "-wal", ec);
    const std::string where =
        ec || wal == 0
            ? "; " + options_.db_path +
                  "-wal holds nothing, so nothing committed is lost (the data is all in " +
                  options_.db_path + ")"
            : "; the committed data is still in " + options_.db_path + "-wal (" +
                  std::to_string(wal) + " bytes), and is read from there";
    return Error{options_.db_path + ": WAL checkpoint failed: " + impl_->db.message() + " (" +
                 sqlite3_errstr(rc) + ")" + where};
  }
  impl_->wal_pages = 0;
  return ok_result();
}

Result<void> CorrectionStore::probe_writable() {
  if (options_.read_only) return Error{options_.db_path + " is open read-only"};
  if (auto space = make_room(1); !space) return space;
  // A real write that is rolled back: fails as a commit would on a read-only file.
  auto probed = impl_->db.exec("BEGIN IMMEDIATE");
  if (probed) probed = impl_->db.exec("UPDATE meta SET value = value WHERE key = 'store_id'");
  (void)impl_->db.exec("ROLLBACK");
  if (!probed) return Error{"storage error: " + probed.error().message};
  return ok_result();
}

void CorrectionStore::each_version(std::uint64_t after_revision,
                                   const std::function<void(const StoredVersion&)>& visit) const {
  Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns +
                     ", op FROM versions WHERE revision > ?1 ORDER BY revision")
                        .c_str());
  s.bind_u(1, after_revision);
  while (s.step()) {
    auto c = read_version(s, options_.decision);
    if (!c) throw std::runtime_error(c.error().message);
    const auto op = s.i64(18);
    if (op < 0 || op > static_cast<std::int64_t>(ChangeOp::kRevert)) {
      throw std::runtime_error("revision " + std::to_string(c.value().revision) + ": bad op");
    }
    visit(StoredVersion{std::move(c).value(), static_cast<ChangeOp>(op)});
  }
}

void CorrectionStore::each_request(const std::function<void(const StoredRequest&)>& visit) const {
  Stmt s(impl_->db,
         "SELECT incarnation, client_id, request_id, revision, correction_id, conflicts FROM "
         "requests ORDER BY revision, incarnation, client_id, request_id");
  while (s.step()) {
    visit(StoredRequest{s.u64(0), static_cast<std::uint32_t>(s.u64(1)), s.u64(2), s.u64(3),
                        s.u64(4), decode_ids(s.text(5))});
  }
}

Result<void> CorrectionStore::append_migrated(const std::vector<StoredVersion>& versions,
                                              const std::vector<StoredRequest>& requests,
                                              std::uint32_t store_id, std::uint64_t store_uuid) {
  if (options_.read_only || revision_ != 0) {
    return Error{options_.db_path + ": migrate needs a new, empty database (it is at revision " +
                 std::to_string(revision_) + ")"};
  }
  std::map<std::uint64_t, core::Correction> newest;
  StoreCounters counters;
  try {
    impl_->begin->reset();
    impl_->begin->step();
    for (const auto& v : versions) {
      bind_version(*impl_->insert_version, v.correction, v.op);
      impl_->insert_version->step();
      newest[v.correction.id] = v.correction;
    }
    for (const auto& q : requests) {
      impl_->insert_request->reset()
          .bind(1, static_cast<std::int64_t>(q.client_id))
          .bind_u(2, q.request_id)
          .bind_u(3, q.revision)
          .bind_u(4, q.correction_id)
          .bind(5, encode_ids(q.conflicts))
          .bind_u(6, q.incarnation);
      impl_->insert_request->step();
    }
    std::vector<core::Correction> live;
    for (const auto& [id, c] : newest) {
      if (is_approval(c)) {
        ++counters.approvals;
        counters.live_approvals += c.live ? 1 : 0;
        continue;
      }
      ++counters.corrections;
      if (!c.live) continue;
      (c.point == core::DecisionPoint::kAction ? counters.live_action : counters.live_dribble) += 1;
      live.push_back(c);
    }
    for (const auto& [low, high] : conflict_pairs(live)) {
      impl_->insert_conflict->reset().bind_u(1, low).bind_u(2, high).step();
      ++counters.conflict_pairs;
    }
    counters.requests = requests.size();
    write_counters(counters);
    Stmt meta(impl_->db, "UPDATE meta SET value = ?2 WHERE key = ?1");
    meta.bind(1, std::string("store_id")).bind(2, std::to_string(store_id)).step();
    meta.reset().bind(1, std::string("store_uuid")).bind(2, std::to_string(store_uuid)).step();
    impl_->commit->reset();
    impl_->commit->step();
  } catch (const std::exception& e) {
    std::vector<ChangeOutcome> none;
    roll_back(e.what(), none);
    return Error{options_.db_path + ": migrate: " + e.what()};
  }
  return ok_result();
}

Result<std::optional<FileLock>> FileLock::try_acquire(const std::string& db_path) {
  const std::string path = db_path + ".lock";
  const auto parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Error{path + ": cannot open lock file: " + std::strerror(errno)};
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return std::optional<FileLock>{};
  }
  return std::optional<FileLock>(FileLock(fd));
}

FileLock::FileLock(FileLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace cdemo::store
