#include "cdemo/store/store.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cdemo/core/free_space.hpp"
#include "cdemo/core/similarity.hpp"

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

  Stmt& reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
    return *this;
  }
  Stmt& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Stmt& bind_u(int i, std::uint64_t v) { return bind(i, static_cast<std::int64_t>(v)); }
  Stmt& bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Stmt& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& bind_blob(int i, const void* data, std::size_t size) {
    sqlite3_bind_blob(stmt_, i, data, static_cast<int>(size), SQLITE_TRANSIENT);
    return *this;
  }
  // True with a row, false when done; throws on error.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(db_->message());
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
    "state_robot, state_time_ns, action, slot, author_robot, teacher, created_ns, live";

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

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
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
      .bind(17, static_cast<std::int64_t>(c.live ? 1 : 0));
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
  r.author_robot = c.author_robot;
  r.teacher = c.teacher;
  return r;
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
  decision.validate();
}

struct CorrectionStore::Impl {
  Db db;
  std::unique_ptr<Stmt> begin;
  std::unique_ptr<Stmt> commit;
  std::unique_ptr<Stmt> rollback;
  std::unique_ptr<Stmt> insert_version;
  std::unique_ptr<Stmt> insert_request;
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
  }
}

namespace {

// Whether `path` is to be a new database; an Error for a file that is not ours to open.
Result<bool> inspect_file(const StoreOptions& options) {
  const std::string& path = options.db_path;
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (!exists) {
    if (!options.create_if_missing) return Error{path + ": no such file"};
    const auto parent = fs::path(path).parent_path();
    if (!parent.empty()) {
      fs::create_directories(parent, ec);
      if (ec) return Error{parent.string() + ": cannot create folder: " + ec.message()};
    }
    return true;
  }
  if (!fs::is_regular_file(path, ec)) return Error{path + ": not a regular file"};
  const auto size = fs::file_size(path, ec);
  if (ec) return Error{path + ": " + ec.message()};
  if (size == 0) return true;  // SQLite's own reading of an empty file: a new database
  // Look at the header ourselves first: SQLite must not touch a foreign file.
  std::ifstream in(path, std::ios::binary);
  char header[16] = {};
  in.read(header, sizeof(header));
  if (in.gcount() != 16 || std::memcmp(header, "SQLite format 3\0", 16) != 0) {
    return Error{path + ": not an SQLite database (bad header); refusing to open it"};
  }
  return false;
}

// Only reads until the file is known to be ours and sound.
Result<void> check_existing(const Db& db, const std::string& path) {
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

Result<void> create_schema(const Db& db, const std::string& path) {
  if (auto r = db.exec("BEGIN IMMEDIATE"); !r) return Error{path + ": " + r.error().message};
  auto created = create_schema_v1(db);
  if (created) created = db.exec(kMigrateV1ToV2);
  if (created) created = db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  if (created) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(now_ns()) ^
                        static_cast<std::uint64_t>(getpid()));
    const auto id = static_cast<std::uint32_t>(rng() % 0xFFFFFFFEULL) + 1;
    created = db.exec("INSERT INTO meta VALUES('store_id', '" + std::to_string(id) +
                      "'), ('created_ns', '" + std::to_string(now_ns()) + "')");
  }
  if (created) created = db.exec("COMMIT");
  if (!created) {
    (void)db.exec("ROLLBACK");
    return Error{path + ": cannot create schema: " + created.error().message};
  }
  return ok_result();
}

Result<void> migrate_if_old(const Db& db, const std::string& path) {
  auto version = pragma_int(db, "PRAGMA user_version");
  if (!version || version.value() >= kSchemaVersion) return ok_result();
  if (auto r = db.exec("BEGIN IMMEDIATE"); !r) return Error{path + ": " + r.error().message};
  auto migrated = db.exec(kMigrateV1ToV2);
  if (migrated) migrated = db.exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  if (migrated) migrated = db.exec("COMMIT");
  if (!migrated) {
    (void)db.exec("ROLLBACK");
    return Error{path + ": migration from schema 1 failed: " + migrated.error().message};
  }
  return ok_result();
}

}  // namespace

Result<void> CorrectionStore::prepare_statements() {
  auto& impl = *impl_;
  const Db& db = impl.db;
  try {
    impl.begin = std::make_unique<Stmt>(db, "BEGIN IMMEDIATE");
    impl.commit = std::make_unique<Stmt>(db, "COMMIT");
    impl.rollback = std::make_unique<Stmt>(db, "ROLLBACK");
    impl.insert_version = std::make_unique<Stmt>(
        db, (std::string("INSERT INTO versions(") + kVersionColumns +
             ") VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17)")
                .c_str());
    impl.insert_request = std::make_unique<Stmt>(
        db,
        "INSERT INTO requests(client_id, request_id, revision, correction_id, conflicts) "
        "VALUES(?1,?2,?3,?4,?5)");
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
  Db& db = store->impl_->db;
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX | (fresh ? SQLITE_OPEN_CREATE : 0);
  if (auto opened = db.open(path, flags); !opened) return opened.error();
  if (!fresh) {
    if (auto checked = check_existing(db, path); !checked) return checked.error();
  }
  if (auto r = db.exec("PRAGMA journal_mode=WAL"); !r)
    return Error{path + ": " + r.error().message};
  if (auto r = db.exec("PRAGMA synchronous=FULL"); !r)
    return Error{path + ": " + r.error().message};
  auto schema = fresh ? create_schema(db, path) : migrate_if_old(db, path);
  if (!schema) return schema.error();
  if (auto prepared = store->prepare_statements(); !prepared) return prepared.error();
  if (auto loaded = store->load(); !loaded) return Error{path + ": " + loaded.error().message};
  return store;
}

Result<void> CorrectionStore::load() {
  const Db& db = impl_->db;
  try {
    {
      Stmt s(db, "SELECT value FROM meta WHERE key = 'store_id'");
      if (s.step()) store_id_ = static_cast<std::uint32_t>(std::stoul(s.text(0)));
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
      ++expected;
      auto it = newest_.find(correction.id);
      const std::uint32_t want = it == newest_.end() ? 1 : it->second.version + 1;
      if (correction.version != want) {
        return Error{"correction " + std::to_string(correction.id) + ": version " +
                     std::to_string(correction.version) + " follows version " +
                     std::to_string(want - 1)};
      }
      if (it != newest_.end()) newest_by_revision_.erase(it->second.revision);
      newest_by_revision_[correction.revision] = correction.id;
      next_id_ = std::max(next_id_, correction.id + 1);
      newest_[correction.id] = correction;
    }
    revision_ = expected - 1;
    for (const auto& [id, c] : newest_) {
      if (c.live) index_.upsert(c);
    }
    Stmt r(db, "SELECT client_id, request_id, revision, correction_id, conflicts FROM requests");
    while (r.step()) {
      requests_[r.u64(0)][r.u64(1)] = RequestRecord{r.u64(2), r.u64(3), decode_ids(r.text(4))};
    }
  } catch (const std::exception& e) {
    return Error{std::string("cannot load: ") + e.what()};
  }
  return ok_result();
}

// The state of one commit() call: changes of this batch, seen by later requests of
// the same batch, and published only once the transaction is durable.
struct CorrectionStore::Batch {
  explicit Batch(const CorrectionStore& store)
      : revision(store.revision_), next_id(store.next_id_), similarity(store.options_.decision) {}
  std::unordered_map<std::uint64_t, core::Correction> overlay;
  std::map<std::pair<std::uint32_t, std::uint64_t>, std::size_t> requests;  // key -> index
  std::uint64_t revision;
  std::uint64_t next_id;
  bool wrote = false;
  core::StateSimilarity similarity;
};

const core::Correction* CorrectionStore::newest_in(const Batch& batch, std::uint64_t id) const {
  if (auto it = batch.overlay.find(id); it != batch.overlay.end()) return &it->second;
  if (auto it = newest_.find(id); it != newest_.end()) return &it->second;
  return nullptr;
}

std::vector<std::uint64_t> CorrectionStore::live_conflicts(const Batch& batch,
                                                           const core::Correction& c) const {
  std::vector<std::uint64_t> out;
  for (auto id : index_.conflicts(c.point, c.state, c.choice, c.id)) {
    const auto* current = newest_in(batch, id);
    if (current != nullptr && current->live && !(current->choice == c.choice)) out.push_back(id);
  }
  // Changes earlier in this batch are not in the index yet.
  for (const auto& [id, other] : batch.overlay) {
    if (id == c.id || !other.live || other.point != c.point || other.choice == c.choice) continue;
    if (newest_.count(id) != 0 && newest_.at(id).live && newest_.at(id).choice == other.choice) {
      continue;  // unchanged in the index; already considered
    }
    if (batch.similarity.similarity(c.state, other.state) > options_.decision.tau) {
      out.push_back(id);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool CorrectionStore::answer_duplicate(Batch& batch, const ChangeRequest& r, std::size_t i,
                                       std::vector<ChangeOutcome>& outcomes) const {
  ChangeOutcome& out = outcomes[i];
  const auto key = std::make_pair(r.client_id, r.request_id);
  if (auto b = batch.requests.find(key); b != batch.requests.end()) {
    const auto& original = outcomes[b->second];
    out = original;
    out.versions.clear();
    if (original.status == ChangeOutcome::Status::kCommitted) {
      out.status = ChangeOutcome::Status::kDuplicate;
    }
    return true;
  }
  if (auto c = requests_.find(r.client_id); c != requests_.end()) {
    if (auto q = c->second.find(r.request_id); q != c->second.end()) {
      out.status = ChangeOutcome::Status::kDuplicate;
      out.revision = q->second.revision;
      out.correction_id = q->second.correction_id;
      out.conflicts = q->second.conflicts;
      return true;
    }
  }
  batch.requests[key] = i;
  return false;
}

std::vector<core::Correction> CorrectionStore::added(Batch& batch, const ChangeRequest& r,
                                                     std::int64_t created) {
  core::Correction c;
  c.id = batch.next_id++;
  c.point = r.point;
  c.state = r.state;
  c.choice = r.choice;
  if (c.point == core::DecisionPoint::kAction) {
    c.choice.slot = -1;
  } else {
    c.choice.action = core::Action::kDribble;
  }
  c.author_robot = r.author_robot;
  c.teacher = r.teacher;
  c.created_ns = created;
  c.version = 1;
  c.live = true;
  return {std::move(c)};
}

const core::Correction* CorrectionStore::live_target(const Batch& batch, const ChangeRequest& r,
                                                     std::string& reason) const {
  const auto* current = newest_in(batch, r.target_id);
  if (current == nullptr) {
    reason = "target_id: no correction " + std::to_string(r.target_id);
  } else if (!current->live) {
    reason = "target_id: correction " + std::to_string(r.target_id) + " is retracted";
  } else if (r.target_revision != 0 && r.target_revision != current->revision) {
    reason = "target_revision: correction " + std::to_string(r.target_id) + " is at revision " +
             std::to_string(current->revision) + ", not " + std::to_string(r.target_revision);
  }
  return reason.empty() ? current : nullptr;
}

// The next version of `c`, made now by the request's teacher (or c's when none).
core::Correction CorrectionStore::next_version(const core::Correction& c, const ChangeRequest& r,
                                               std::int64_t created) {
  core::Correction next = c;
  next.version += 1;
  next.created_ns = created;
  next.teacher = r.teacher.empty() ? next.teacher : r.teacher;
  return next;
}

std::vector<core::Correction> CorrectionStore::superseded(const Batch& batch,
                                                          const ChangeRequest& r,
                                                          std::int64_t created,
                                                          std::string& reason) const {
  const auto* current = live_target(batch, r, reason);
  if (current == nullptr) return {};
  core::Correction c = next_version(*current, r, created);
  core::Choice choice = r.choice;
  if (c.point == core::DecisionPoint::kAction) {
    choice.slot = -1;
  } else if (choice.slot < 0) {
    reason = "choice.slot: a dribble_direction correction needs a slot in [0, " +
             std::to_string(options_.decision.slot_count - 1) + "]";
    return {};
  } else {
    choice.action = core::Action::kDribble;
  }
  if (choice == c.choice) {
    reason = "choice: correction " + std::to_string(c.id) + " already says " +
             core::describe(c.point, choice);
    return {};
  }
  c.choice = choice;
  return {std::move(c)};
}

std::vector<core::Correction> CorrectionStore::retracted(const Batch& batch, const ChangeRequest& r,
                                                         std::int64_t created,
                                                         std::string& reason) const {
  const auto* current = live_target(batch, r, reason);
  if (current == nullptr) return {};
  core::Correction c = next_version(*current, r, created);
  c.live = false;
  return {std::move(c)};
}

std::unordered_map<std::uint64_t, core::Correction> CorrectionStore::live_set_at(
    std::uint64_t revision) const {
  std::unordered_map<std::uint64_t, core::Correction> then;
  Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns +
                     " FROM versions v WHERE revision = (SELECT MAX(revision) FROM versions w "
                     "WHERE w.correction_id = v.correction_id AND w.revision <= ?1)")
                        .c_str());
  s.bind_u(1, revision);
  while (s.step()) {
    auto c = read_version(s, options_.decision);
    if (!c) throw std::runtime_error(c.error().message);
    then[c.value().id] = std::move(c).value();
  }
  return then;
}

std::vector<core::Correction> CorrectionStore::reverted(const Batch& batch, const ChangeRequest& r,
                                                        std::int64_t created,
                                                        std::string& reason) const {
  if (r.target_revision > batch.revision) {
    reason = "target_revision: " + std::to_string(r.target_revision) +
             " is after the current revision " + std::to_string(batch.revision);
    return {};
  }
  // The live set at the target revision, from the history.
  const auto then = live_set_at(r.target_revision);
  std::set<std::uint64_t> ids;
  for (const auto& [id, c] : newest_) ids.insert(id);
  for (const auto& [id, c] : batch.overlay) ids.insert(id);
  std::vector<core::Correction> versions;
  for (auto id : ids) {
    const core::Correction* now = newest_in(batch, id);
    const auto past = then.find(id);
    const bool live_then = past != then.end() && past->second.live;
    if (live_then) {
      if (now->live && now->choice == past->second.choice) continue;
      core::Correction c = next_version(*now, r, created);
      c.live = true;
      c.choice = past->second.choice;
      versions.push_back(std::move(c));
    } else if (now->live) {
      core::Correction c = next_version(*now, r, created);
      c.live = false;
      versions.push_back(std::move(c));
    }
  }
  return versions;
}

std::vector<core::Correction> CorrectionStore::versions_for(Batch& batch, const ChangeRequest& r,
                                                            std::string& reason) {
  const auto created = now_ns();
  switch (r.op) {
    case ChangeOp::kAdd:
      return added(batch, r, created);
    case ChangeOp::kSupersede:
      return superseded(batch, r, created, reason);
    case ChangeOp::kRetract:
      return retracted(batch, r, created, reason);
    case ChangeOp::kRevert:
      return reverted(batch, r, created, reason);
  }
  return {};
}

void CorrectionStore::write(Batch& batch, const ChangeRequest& r,
                            std::vector<core::Correction> versions, ChangeOutcome& out) {
  for (auto& v : versions) {
    v.revision = ++batch.revision;
    bind_version(*impl_->insert_version, v, r.op);
    impl_->insert_version->step();
    batch.overlay[v.id] = v;
  }
  out.status = ChangeOutcome::Status::kCommitted;
  out.revision = batch.revision;
  if (!versions.empty()) out.correction_id = versions.back().id;
  if (r.op == ChangeOp::kAdd || r.op == ChangeOp::kSupersede) {
    out.conflicts = live_conflicts(batch, versions.back());
  }
  impl_->insert_request->reset()
      .bind(1, static_cast<std::int64_t>(r.client_id))
      .bind_u(2, r.request_id)
      .bind_u(3, out.revision)
      .bind_u(4, out.correction_id)
      .bind(5, encode_ids(out.conflicts));
  impl_->insert_request->step();
  out.versions = std::move(versions);
  batch.wrote = true;
}

void CorrectionStore::apply(Batch& batch, const std::vector<ChangeRequest>& requests, std::size_t i,
                            std::vector<ChangeOutcome>& outcomes) {
  const ChangeRequest& r = requests[i];
  ChangeOutcome& out = outcomes[i];
  if (answer_duplicate(batch, r, i, outcomes)) return;
  if (auto valid = validate_request(r, options_.decision); !valid) {
    out.status = ChangeOutcome::Status::kRejected;
    out.reason = valid.error().message;
    return;
  }
  auto versions = versions_for(batch, r, out.reason);
  if (!out.reason.empty()) {
    out.status = ChangeOutcome::Status::kRejected;
    return;
  }
  write(batch, r, std::move(versions), out);
}

void CorrectionStore::roll_back(const std::exception& e, std::vector<ChangeOutcome>& outcomes) {
  impl_->rollback->reset();
  try {
    impl_->rollback->step();
  } catch (const std::exception&) {
    // Already rolled back by SQLite (e.g. after an I/O error).
  }
  for (auto& out : outcomes) {
    if (out.status == ChangeOutcome::Status::kCommitted) {
      out = ChangeOutcome{};
      out.status = ChangeOutcome::Status::kRetryLater;
      out.reason = std::string("storage error: ") + e.what();
    }
  }
}

void CorrectionStore::make_visible(const Batch& batch, const std::vector<ChangeRequest>& requests,
                                   const std::vector<ChangeOutcome>& outcomes) {
  revision_ = batch.revision;
  next_id_ = batch.next_id;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const auto& out = outcomes[i];
    if (out.status != ChangeOutcome::Status::kCommitted || out.revision == 0) continue;
    if (batch.requests.at({requests[i].client_id, requests[i].request_id}) != i) continue;
    requests_[requests[i].client_id][requests[i].request_id] =
        RequestRecord{out.revision, out.correction_id, out.conflicts};
  }
  for (const auto& [id, c] : batch.overlay) {
    if (auto it = newest_.find(id); it != newest_.end())
      newest_by_revision_.erase(it->second.revision);
    newest_by_revision_[c.revision] = id;
    if (c.live) {
      index_.upsert(c);
    } else {
      index_.erase(id);
    }
    newest_[id] = c;
  }
}

std::vector<ChangeOutcome> CorrectionStore::commit(const std::vector<ChangeRequest>& requests) {
  std::vector<ChangeOutcome> outcomes(requests.size());
  Batch batch(*this);
  try {
    impl_->begin->reset();
    impl_->begin->step();
    for (std::size_t i = 0; i < requests.size(); ++i) apply(batch, requests, i, outcomes);
    impl_->commit->reset();
    impl_->commit->step();
  } catch (const std::exception& e) {
    roll_back(e, outcomes);
    return outcomes;
  }
  // Durable: make it visible.
  if (batch.wrote) make_visible(batch, requests, outcomes);
  return outcomes;
}

std::vector<core::Correction> CorrectionStore::newest_after(std::uint64_t after_revision) const {
  std::vector<core::Correction> out;
  for (auto it = newest_by_revision_.upper_bound(after_revision); it != newest_by_revision_.end();
       ++it) {
    out.push_back(newest_.at(it->second));
  }
  return out;
}

Result<std::vector<core::Correction>> CorrectionStore::live_at(
    std::optional<std::uint64_t> revision) const {
  std::vector<core::Correction> out;
  if (!revision || *revision >= revision_) {
    for (const auto& [rev, id] : newest_by_revision_) {
      const auto& c = newest_.at(id);
      if (c.live) out.push_back(c);
    }
  } else {
    try {
      Stmt s(impl_->db, (std::string("SELECT ") + kVersionColumns +
                         " FROM versions v WHERE revision = (SELECT MAX(revision) FROM versions w "
                         "WHERE w.correction_id = v.correction_id AND w.revision <= ?1)")
                            .c_str());
      s.bind_u(1, *revision);
      while (s.step()) {
        auto c = read_version(s, options_.decision);
        if (!c) return c.error();
        if (c.value().live) out.push_back(std::move(c).value());
      }
    } catch (const std::exception& e) {
      return Error{e.what()};
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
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
    if (c.live) index.upsert(c);
  }
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  for (const auto& c : corrections) {
    if (!c.live) continue;
    for (auto other : index.conflicts(c.point, c.state, c.choice, c.id)) {
      pairs.insert({std::min(c.id, other), std::max(c.id, other)});
    }
  }
  return {pairs.begin(), pairs.end()};
}

StoreStats CorrectionStore::stats() const {
  StoreStats s;
  s.revision = revision_;
  s.corrections = newest_.size();
  for (const auto& [id, c] : newest_) {
    if (c.live) {
      ++s.live;
      (c.point == core::DecisionPoint::kAction ? s.live_action : s.live_dribble) += 1;
    } else {
      ++s.retracted;
    }
  }
  for (const auto& [client, per_client] : requests_) s.requests += per_client.size();
  auto live = live_at();
  if (live) s.conflict_pairs = conflict_pairs(live.value()).size();
  s.schema_version = kSchemaVersion;
  s.store_id = store_id_;
  std::error_code ec;
  s.file_bytes = fs::file_size(options_.db_path, ec);
  return s;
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
    Stmt all(impl_->db, (std::string("SELECT ") + kVersionColumns + " FROM versions").c_str());
    while (all.step()) {
      if (auto c = read_version(all, options_.decision); !c) problems.push_back(c.error().message);
    }
  } catch (const std::exception& e) {
    problems.push_back(e.what());
  }
  return problems;
}

void CorrectionStore::checkpoint() { (void)impl_->db.exec("PRAGMA wal_checkpoint(TRUNCATE)"); }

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
