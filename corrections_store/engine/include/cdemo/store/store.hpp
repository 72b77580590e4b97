#pragma once

#include <cstdint>
#include <exception>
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

inline constexpr int kSchemaVersion = 3;
// PRAGMA application_id of our files: "CDCS".
inline constexpr std::int32_t kApplicationId = 0x43444353;
inline constexpr const char* kDefaultDbPath = "data/corrections.db";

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
  std::uint32_t author_robot = 0;
  std::string teacher;
};

// The request that adds `c` again as a new correction (its point, state, choice,
// author and teacher; ids left 0), as `import` does.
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
  void validate() const;  // throws std::invalid_argument naming the field
};

struct StoreStats {
  std::uint64_t revision = 0;
  std::uint64_t corrections = 0;  // ids ever created
  std::uint64_t live = 0;
  std::uint64_t live_action = 0;
  std::uint64_t live_dribble = 0;
  std::uint64_t retracted = 0;
  std::uint64_t requests = 0;
  std::uint64_t conflict_pairs = 0;
  int schema_version = 0;
  std::uint32_t store_id = 0;
  std::uint64_t store_uuid = 0;
  std::uint64_t file_bytes = 0;
};

struct DiffEntry {
  std::uint64_t id = 0;
  std::optional<core::Correction> before;  // live version at the first revision
  std::optional<core::Correction> after;   // live version at the second revision
};

// One store file. Not thread-safe: the service serialises access on its commit thread.
class CorrectionStore {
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
  [[nodiscard]] std::vector<ChangeOutcome> commit(const std::vector<ChangeRequest>& requests);

  [[nodiscard]] std::uint64_t revision() const { return revision_; }
  [[nodiscard]] std::size_t live_count() const { return index_.size(); }
  [[nodiscard]] std::uint32_t store_id() const { return store_id_; }
  // Random 64-bit identity drawn when the database was created (or, for an older
  // file, when it was first opened for writing): a recreated database has another.
  [[nodiscard]] std::uint64_t store_uuid() const { return store_uuid_; }
  [[nodiscard]] int schema_version() const { return kSchemaVersion; }
  [[nodiscard]] const core::DecisionConfig& decision_config() const { return options_.decision; }

  // The newest version of every correction whose newest revision is above
  // `after_revision` (retracted ones included), in revision order.
  [[nodiscard]] std::vector<core::Correction> newest_after(std::uint64_t after_revision) const;
  // The live corrections at `revision` (default: now), by id.
  [[nodiscard]] Result<std::vector<core::Correction>> live_at(
      std::optional<std::uint64_t> revision = std::nullopt) const;
  // Every version of one correction, oldest first; an error if the id is unknown.
  [[nodiscard]] Result<std::vector<core::Correction>> history(std::uint64_t id) const;
  // Corrections whose live version differs between the two revisions.
  [[nodiscard]] Result<std::vector<DiffEntry>> diff(std::uint64_t from, std::uint64_t to) const;
  // Conflicting pairs (a < b) among `corrections`.
  [[nodiscard]] std::vector<std::pair<std::uint64_t, std::uint64_t>> conflict_pairs(
      const std::vector<core::Correction>& corrections) const;
  [[nodiscard]] StoreStats stats() const;
  // PRAGMA integrity_check plus the store's invariants (contiguous revisions and
  // versions, one request row per change). Empty when all is well.
  [[nodiscard]] std::vector<std::string> check() const;
  // Copies the WAL into the main file (on clean shutdown).
  void checkpoint();

 private:
  struct Impl;
  struct Batch;  // the state of one commit() call
  explicit CorrectionStore(StoreOptions options);
  [[nodiscard]] Result<void> prepare_statements();
  [[nodiscard]] Result<void> load();

  // commit(), by step: duplicates, the versions each operation writes, the write,
  // and (once durable) the in-memory view.
  void apply(Batch& batch, const std::vector<ChangeRequest>& requests, std::size_t i,
             std::vector<ChangeOutcome>& outcomes);
  bool answer_duplicate(Batch& batch, const ChangeRequest& r, std::size_t i,
                        std::vector<ChangeOutcome>& outcomes) const;
  // The versions a validated request writes; `reason` set when it is refused.
  std::vector<core::Correction> versions_for(Batch& batch, const ChangeRequest& r,
                                             std::string& reason);
  static std::vector<core::Correction> added(Batch& batch, const ChangeRequest& r,
                                             std::int64_t created);
  std::vector<core::Correction> superseded(const Batch& batch, const ChangeRequest& r,
                                           std::int64_t created, std::string& reason) const;
  std::vector<core::Correction> retracted(const Batch& batch, const ChangeRequest& r,
                                          std::int64_t created, std::string& reason) const;
  std::vector<core::Correction> reverted(const Batch& batch, const ChangeRequest& r,
                                         std::int64_t created, std::string& reason) const;
  const core::Correction* live_target(const Batch& batch, const ChangeRequest& r,
                                      std::string& reason) const;
  static core::Correction next_version(const core::Correction& c, const ChangeRequest& r,
                                       std::int64_t created);
  std::unordered_map<std::uint64_t, core::Correction> live_set_at(std::uint64_t revision) const;
  const core::Correction* newest_in(const Batch& batch, std::uint64_t id) const;
  std::vector<std::uint64_t> live_conflicts(const Batch& batch, const core::Correction& c) const;
  void write(Batch& batch, const ChangeRequest& r, std::vector<core::Correction> versions,
             ChangeOutcome& out);
  void roll_back(const std::exception& e, std::vector<ChangeOutcome>& outcomes);
  void make_visible(const Batch& batch, const std::vector<ChangeRequest>& requests,
                    const std::vector<ChangeOutcome>& outcomes);

  StoreOptions options_;
  std::unique_ptr<Impl> impl_;
  std::uint64_t revision_ = 0;
  std::uint64_t next_id_ = 1;
  std::uint32_t store_id_ = 0;
  std::uint64_t store_uuid_ = 0;
  std::unordered_map<std::uint64_t, core::Correction> newest_;
  std::map<std::uint64_t, std::uint64_t> newest_by_revision_;  // revision -> id
  struct RequestRecord {
    std::uint64_t revision = 0;
    std::uint64_t correction_id = 0;
    std::vector<std::uint64_t> conflicts;
  };
  // By requester (request_key) and request id.
  std::map<std::pair<std::uint64_t, std::uint32_t>,
           std::unordered_map<std::uint64_t, RequestRecord>>
      requests_;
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
