#pragma once

#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/store/conflict_index.hpp"

// The versioned correction database (docs/store.md): every committed change gets the
// next store-wide revision, nothing is overwritten, and the database can be read as
// of any revision. SQLite in WAL mode with synchronous=FULL; sqlite3.h stays in the
// sources.
namespace cdemo::store {

inline constexpr int kSchemaVersion = 5;
// PRAGMA application_id of our files: "CDCS".
inline constexpr std::int32_t kApplicationId = 0x43444353;
inline constexpr const char* kDefaultDbPath = "data/corrections.db";
// What a transaction may add to the WAL, for the free-space check: a few pages per
// transaction (b-tree roots, meta, the commit frame) and at most about one page per
// request (docs/store.md, "Disk use", has the measured figures).
inline constexpr std::uint64_t kBytesPerBatch = 64ULL << 10;
inline constexpr std::uint64_t kBytesPerRequest = 4ULL << 10;

enum class ChangeOp : std::uint8_t { kAdd, kSupersede, kRetract, kRevert };
[[nodiscard]] std::string_view to_string(ChangeOp op);

// A change asked of the store, as received (not validated yet).
struct ChangeRequest {
  std::uint32_t client_id = 0;  // the reply address
  std::uint64_t request_id = 0;
  // The client's random incarnation (docs/topics.md, "Identities"). The idempotence
  // key is (incarnation, request_id); 0 (an older client) falls back to
  // (client_id, request_id), the key of schema 2.
  std::uint64_t incarnation = 0;
  ChangeOp op = ChangeOp::kAdd;
  std::uint64_t target_id = 0;        // kSupersede, kRetract
  std::uint64_t target_revision = 0;  // kRevert: the revision to go back to;
                                      // kSupersede/kRetract: expected newest revision (0: any)
  core::DecisionPoint point = core::DecisionPoint::kAction;  // kAdd
  core::ObservedState state;                                 // kAdd
  core::Choice choice;                                       // kAdd, kSupersede
  // kAdd: a correction or an approval (docs/store.md, "Approvals"); the other
  // operations keep their target's kind.
  core::CorrectionKind kind = core::CorrectionKind::kCorrection;
  std::uint32_t author_robot = 0;
  std::string teacher;
};

// The request that adds `c` again as a new record of its kind (its point, state,
// choice, kind, author and teacher; ids left 0), as `import` does.
[[nodiscard]] ChangeRequest add_request(const core::Correction& c);

inline constexpr std::size_t kMaxTeacherLength = 64;

// Checks what can be checked without the database: ids, slot count, distances,
// decision point, a choice valid for the point (kAdd), string sizes. Names the field.
[[nodiscard]] Result<void> validate_request(const ChangeRequest& request,
                                            const core::DecisionConfig& config);

struct ChangeOutcome {
  enum class Status { kCommitted, kDuplicate, kRejected, kRetryLater };
  Status status = Status::kRejected;
  std::uint64_t revision = 0;  // last revision of the change (the original one if duplicate)
  std::uint64_t correction_id = 0;
  std::string reason;
  std::vector<std::uint64_t> conflicts;
  std::vector<core::Correction> versions;  // versions written by this change, in order
};

struct StoreOptions {
  std::string db_path = kDefaultDbPath;
  core::DecisionConfig decision;
  bool create_if_missing = true;
  // With create_if_missing: also make the database's folder when it is missing (the
  // server's default path). Without it a missing folder is an error.
  bool create_folder = true;
  // Reading only (list, stats, show, ...): SQLITE_OPEN_READONLY, no journal-mode
  // change, no migration, nothing loaded into memory; a missing or empty file is an
  // error. commit() answers kRetryLater.
  bool read_only = false;
  // Refuse new work (kRetryLater "disk nearly full") when the database's file system
  // has less than this free beside the WAL and the batch (room left to checkpoint).
  std::uint64_t disk_reserve_bytes = 16ULL << 20;
  // PASSIVE checkpoint after a commit once the WAL holds this many pages; the WAL is
  // truncated to journal_size_limit afterwards.
  int wal_checkpoint_pages = 256;
  std::int64_t journal_size_limit_bytes = 4LL << 20;
  void validate() const;  // throws std::invalid_argument naming the field
};

// Approvals are not corrections: `corrections`, `live` and `retracted` count
// corrections only, and approvals have counts of their own.
struct StoreStats {
  std::uint64_t revision = 0;
  std::uint64_t corrections = 0;  // correction ids ever created
  std::uint64_t live = 0;
  std::uint64_t live_action = 0;
  std::uint64_t live_dribble = 0;
  std::uint64_t retracted = 0;
  std::uint64_t approvals = 0;       // approval ids ever created
  std::uint64_t live_approvals = 0;  // of them, not retracted
  std::uint64_t requests = 0;
  std::uint64_t conflict_pairs = 0;
  int schema_version = 0;
  std::uint32_t store_id = 0;
  std::uint64_t store_uuid = 0;
  std::uint64_t file_bytes = 0;
  std::uint64_t wal_bytes = 0;
};

// The store's counters, kept in `meta` and updated in the transaction of every change
// (so `stats` reads them instead of scanning).
struct StoreCounters {
  std::uint64_t corrections = 0;  // of kind correction; live_* too
  std::uint64_t live_action = 0;
  std::uint64_t live_dribble = 0;
  std::uint64_t requests = 0;
  std::uint64_t conflict_pairs = 0;
  std::uint64_t approvals = 0;  // schema 5
  std::uint64_t live_approvals = 0;
  friend bool operator==(const StoreCounters&, const StoreCounters&) = default;
};

struct DiffEntry {
  std::uint64_t id = 0;
  std::optional<core::Correction> before;  // live version at the first revision
  std::optional<core::Correction> after;   // live version at the second revision
};

// What the store's DDS service and its CLI need of a storage engine (docs/store.md,
// "Storage engines"): the SQLite file (CorrectionStore, the default) or an etcd
// cluster (EtcdStore). Both keep the store's own contiguous revisions, idempotent
// requests and the conflict check; a commit is durable when it returns.
// One stored version with the operation that wrote it, in revision order (migrate).
struct StoredVersion {
  core::Correction correction;
  ChangeOp op = ChangeOp::kAdd;
};

// One idempotency record: the answer a repeat of (incarnation, client, request) gets.
struct StoredRequest {
  std::uint64_t incarnation = 0;
  std::uint32_t client_id = 0;  // 0 when the incarnation is set
  std::uint64_t request_id = 0;
  std::uint64_t revision = 0;
  std::uint64_t correction_id = 0;
  std::vector<std::uint64_t> conflicts;
};

class StorageEngine {
 public:
  virtual ~StorageEngine() = default;
  StorageEngine() = default;
  StorageEngine(const StorageEngine&) = delete;
  StorageEngine& operator=(const StorageEngine&) = delete;

  // "sqlite" or "etcd", and where (the file, or the endpoints and key prefix).
  [[nodiscard]] virtual std::string engine_name() const = 0;
  [[nodiscard]] virtual std::string location() const = 0;
  // Whether the storage answered the last call (etcd: a quorum of the cluster did;
  // SQLite: a local file, always true).
  [[nodiscard]] virtual bool quorum_answers() const { return true; }

  // Validates and commits every request as one group commit, durable when this
  // returns. One outcome per request, in order; when the commit fails nothing is
  // changed and every would-be change gets kRetryLater with the reason.
  [[nodiscard]] virtual std::vector<ChangeOutcome> commit(
      const std::vector<ChangeRequest>& requests) = 0;
  // The same, and every change of `requests` becomes visible at once, as one (an
  // import). SQLite: commit() is one transaction already. etcd: commit() may make a
  // large group visible in several Txns; this makes it one.
  [[nodiscard]] virtual std::vector<ChangeOutcome> commit_as_one(
      const std::vector<ChangeRequest>& requests) {
    return commit(requests);
  }

  [[nodiscard]] virtual std::uint64_t revision() const = 0;
  // Live corrections; approvals are not counted.
  [[nodiscard]] virtual std::size_t live_count() const = 0;
  // Whether the engine keeps approvals (docs/store.md, "Approvals"): the SQLite file
  // does; the etcd engine does not yet, and the service refuses approvals for it.
  [[nodiscard]] virtual bool keeps_approvals() const { return false; }
  [[nodiscard]] virtual bool read_only() const = 0;
  [[nodiscard]] virtual std::uint32_t store_id() const = 0;
  [[nodiscard]] virtual std::uint64_t store_uuid() const = 0;
  [[nodiscard]] virtual int schema_version() const = 0;
  [[nodiscard]] virtual const core::DecisionConfig& decision_config() const = 0;

  // The newest version of every correction whose newest revision is above
  // `after_revision` (retracted ones included), in revision order; at most `limit`
  // (0: all). Throws std::runtime_error on a storage error.
  virtual void each_newest_after(std::uint64_t after_revision,
                                 const std::function<void(const core::Correction&)>& visit,
                                 std::size_t limit = 0) const = 0;
  [[nodiscard]] virtual std::vector<core::Correction> newest_after(std::uint64_t after_revision,
                                                                   std::size_t limit = 0) const = 0;
  [[nodiscard]] virtual Result<std::vector<core::Correction>> live_at(
      std::optional<std::uint64_t> revision = std::nullopt, std::size_t limit = 0) const = 0;
  [[nodiscard]] virtual Result<std::vector<std::pair<std::uint64_t, std::uint64_t>>>
  live_conflict_pairs(const std::vector<std::uint64_t>& ids = {}) const = 0;
  [[nodiscard]] virtual Result<std::vector<core::Correction>> history(std::uint64_t id) const = 0;
  [[nodiscard]] virtual Result<std::vector<DiffEntry>> diff(std::uint64_t from,
                                                            std::uint64_t to) const = 0;
  [[nodiscard]] virtual std::vector<std::pair<std::uint64_t, std::uint64_t>> conflict_pairs(
      const std::vector<core::Correction>& corrections) const = 0;
  [[nodiscard]] virtual StoreStats stats() const = 0;
  // The store's invariants (contiguous revisions and versions, one request record per
  // change, counters); empty when all is well.
  [[nodiscard]] virtual std::vector<std::string> check() const = 0;
  // Clean shutdown (SQLite: the final WAL checkpoint; etcd: nothing to do).
  [[nodiscard]] virtual Result<void> checkpoint(
      std::chrono::milliseconds busy_wait = std::chrono::milliseconds(5000)) = 0;
  // Whether the storage takes writes now; the service probes with it while unhealthy.
  [[nodiscard]] virtual Result<void> probe_writable() = 0;
  // Picks up what other writers committed (another gateway in front of the same
  // cluster); true when the revision moved. SQLite: the only writer, nothing to do.
  virtual Result<bool> refresh() { return false; }
  // Calls `changed` (on a thread of the engine's) whenever another writer may have
  // committed, so that the caller refresh()es at once instead of on a timer; true when
  // the engine watches. An empty `changed` stops the watch. SQLite: the only writer,
  // false.
  virtual bool watch_others(std::function<void()> /*changed*/) { return false; }

  // Every version in revision order from `after_revision` + 1 and every request
  // record, for `migrate`. Throws std::runtime_error on a storage error.
  virtual void each_version(std::uint64_t after_revision,
                            const std::function<void(const StoredVersion&)>& visit) const = 0;
  virtual void each_request(const std::function<void(const StoredRequest&)>& visit) const = 0;
};

// An approval added to an engine that does not keep them (keeps_approvals()) is
// refused, by the service and the CLI, rather than stored as a correction.
[[nodiscard]] Result<void> engine_accepts(const StorageEngine& engine,
                                          const ChangeRequest& request);

// One store file. Not thread-safe: the service serialises access on its commit thread.
class CorrectionStore final : public StorageEngine {
 public:
  // Opens (or creates) the file. A file that is not an SQLite database, belongs to
  // another schema, comes from a newer version, or fails the integrity check is
  // refused with the reason and is not changed. An older schema is migrated.
  [[nodiscard]] static Result<std::unique_ptr<CorrectionStore>> open(const StoreOptions& options);
  ~CorrectionStore();
  CorrectionStore(const CorrectionStore&) = delete;
  CorrectionStore& operator=(const CorrectionStore&) = delete;

  // Validates and commits every request in one transaction (group commit), durable
  // when this returns. One outcome per request, in order. If the transaction fails
  // nothing is changed and every would-be change gets kRetryLater.
  [[nodiscard]] std::vector<ChangeOutcome> commit(
      const std::vector<ChangeRequest>& requests) override;

  [[nodiscard]] std::uint64_t revision() const override { return revision_; }
  [[nodiscard]] std::size_t live_count() const override {
    return counters_.live_action + counters_.live_dribble;
  }
  [[nodiscard]] bool keeps_approvals() const override { return true; }
  [[nodiscard]] bool read_only() const override { return options_.read_only; }
  [[nodiscard]] std::uint32_t store_id() const override { return store_id_; }
  // Random 64-bit identity drawn when the database was created (or, for an older
  // file, when it was first opened for writing): a recreated database has another.
  [[nodiscard]] std::uint64_t store_uuid() const override { return store_uuid_; }
  [[nodiscard]] int schema_version() const override { return kSchemaVersion; }
  [[nodiscard]] const core::DecisionConfig& decision_config() const override {
    return options_.decision;
  }

  // The newest version of every correction whose newest revision is above
  // `after_revision` (retracted ones included), in revision order.
  // Read from the file, one row at a time (so that republishing a million does not
  // hold them all in memory); throws std::runtime_error on a storage error.
  // At most `limit` of them (0: all).
  void each_newest_after(std::uint64_t after_revision,
                         const std::function<void(const core::Correction&)>& visit,
                         std::size_t limit = 0) const override;
  [[nodiscard]] std::vector<core::Correction> newest_after(std::uint64_t after_revision,
                                                           std::size_t limit = 0) const override;
  // The live corrections at `revision` (default: now), by id; the first `limit`
  // (0: all), read through the versions_by_correction index.
  [[nodiscard]] Result<std::vector<core::Correction>> live_at(
      std::optional<std::uint64_t> revision = std::nullopt, std::size_t limit = 0) const override;
  // The recorded conflicting pairs (a < b) of the current live set that involve one of
  // `ids` (all pairs when `ids` is empty), from the conflicts table.
  [[nodiscard]] Result<std::vector<std::pair<std::uint64_t, std::uint64_t>>> live_conflict_pairs(
      const std::vector<std::uint64_t>& ids = {}) const override;
  // Every version of one correction, oldest first; an error if the id is unknown.
  [[nodiscard]] Result<std::vector<core::Correction>> history(std::uint64_t id) const override;
  // Corrections whose live version differs between the two revisions.
  [[nodiscard]] Result<std::vector<DiffEntry>> diff(std::uint64_t from,
                                                    std::uint64_t to) const override;
  // Conflicting pairs (a < b) among `corrections`.
  [[nodiscard]] std::vector<std::pair<std::uint64_t, std::uint64_t>> conflict_pairs(
      const std::vector<core::Correction>& corrections) const override;
  [[nodiscard]] StoreStats stats() const override;
  // PRAGMA integrity_check plus the store's invariants (contiguous revisions and
  // versions, one request row per change). Empty when all is well.
  [[nodiscard]] std::vector<std::string> check() const override;
  // Copies the WAL into the main file and truncates it (on clean shutdown); an Error
  // with SQLite's message when it cannot (the data is then still in the -wal). It
  // waits at most `busy_wait` for readers in the way (the store's shutdown has a
  // deadline of its own, so its final checkpoint must give up first).
  [[nodiscard]] Result<void> checkpoint(
      std::chrono::milliseconds busy_wait = std::chrono::milliseconds(5000)) override;
  // Whether the file takes writes now (free space, a write lock and an update that is
  // rolled back); the service probes with it while unhealthy.
  [[nodiscard]] Result<void> probe_writable() override;
  [[nodiscard]] std::string engine_name() const override { return "sqlite"; }
  [[nodiscard]] std::string location() const override { return options_.db_path; }
  void each_version(std::uint64_t after_revision,
                    const std::function<void(const StoredVersion&)>& visit) const override;
  void each_request(const std::function<void(const StoredRequest&)>& visit) const override;
  // Writes versions and request records exactly as given (migrate from etcd) into this
  // new, empty database in one transaction, with the counters and conflict pairs they
  // make and the source's store id and uuid; reopen the file to serve it.
  [[nodiscard]] Result<void> append_migrated(const std::vector<StoredVersion>& versions,
                                             const std::vector<StoredRequest>& requests,
                                             std::uint32_t store_id, std::uint64_t store_uuid);
  // Free bytes on the database's file system, and what a batch of `requests` needs.
  [[nodiscard]] Result<void> check_disk_space(std::size_t requests) const;

 private:
  struct Impl;
  struct Batch;  // the state of one commit() call
  struct View;   // the change logic's view of a batch (change_logic.hpp)
  explicit CorrectionStore(StoreOptions options);
  [[nodiscard]] Result<void> prepare_statements();
  [[nodiscard]] Result<void> load();
  [[nodiscard]] Result<void> load_counters();
  [[nodiscard]] Result<void> load_checked_counters();
  [[nodiscard]] Result<void> open_read_only();
  [[nodiscard]] Result<void> finish_migration();
  void check_counters(std::vector<std::string>& problems) const;

  // commit(), by step: duplicates, the versions each operation writes (the change
  // logic, change_logic.hpp), the write, and (once durable) the in-memory view.
  void apply(Batch& batch, const std::vector<ChangeRequest>& requests, std::size_t i,
             std::vector<ChangeOutcome>& outcomes);
  bool answer_duplicate(Batch& batch, const ChangeRequest& r, std::size_t i,
                        std::vector<ChangeOutcome>& outcomes) const;
  std::unordered_map<std::uint64_t, core::Correction> live_set_at(std::uint64_t revision) const;
  // The newest version of `id` (this batch's, else the file's); nullopt if unknown.
  std::optional<core::Correction> newest_in(const Batch& batch, std::uint64_t id) const;
  std::optional<core::Correction> read_revision(std::uint64_t revision) const;
  std::vector<std::uint64_t> live_conflicts(const core::Correction& c) const;
  void write(Batch& batch, const ChangeRequest& r, std::vector<core::Correction> versions,
             ChangeOutcome& out);
  // `before`: the newest version of v's correction before v (in the batch or stored).
  std::vector<std::uint64_t> record_conflicts(Batch& batch, const core::Correction& v,
                                              const std::optional<core::Correction>& before);
  // The conflict index follows the batch as it is written, so that each change is
  // checked against the earlier ones of its batch by the index (not a scan of the
  // batch); undo_index() puts it back if the transaction fails.
  void stage_in_index(Batch& batch, const core::Correction& v,
                      const std::optional<core::Correction>& before);
  void undo_index(Batch& batch);
  void write_counters(const StoreCounters& counters);
  void roll_back(const std::string& reason, std::vector<ChangeOutcome>& outcomes);
  void checkpoint_if_large();
  // check_disk_space, and when it fails with a WAL on disk, a full checkpoint (which
  // truncates the WAL) and the check again.
  [[nodiscard]] Result<void> make_room(std::size_t requests);
  void make_visible(const Batch& batch, const std::vector<ChangeRequest>& requests,
                    const std::vector<ChangeOutcome>& outcomes);

  StoreOptions options_;
  std::unique_ptr<Impl> impl_;
  std::uint64_t revision_ = 0;
  std::uint64_t next_id_ = 1;
  std::uint32_t store_id_ = 0;
  std::uint64_t store_uuid_ = 0;
  // What the change logic needs of the newest version of each correction, by id - 1
  // (ids are dense from 1); the rest of a version is read from the file when needed.
  struct Head {
    std::uint64_t revision = 0;  // 0: no such correction
    std::uint32_t version = 0;
    std::int16_t slot = -1;
    std::uint8_t point = 0;
    std::uint8_t live_action = 0;  // bit 0: live, bit 1: action is dribble, bit 2: approval
  };
  [[nodiscard]] static Head head_of(const core::Correction& c);
  [[nodiscard]] const Head* head(std::uint64_t id) const;
  void set_head(const core::Correction& c);
  std::vector<Head> heads_;
  StoreCounters counters_;
  ConflictIndex index_;
};

// An exclusive advisory lock on "<db>.lock": held by a running store (and by the CLI
// while it writes the file directly), so the CLI can tell whether the store runs.
class FileLock {
 public:
  // nullopt when another process holds it; an Error when the lock file cannot be made.
  [[nodiscard]] static Result<std::optional<FileLock>> try_acquire(const std::string& db_path);
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace cdemo::store
