#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "cdemo/store/conflict_index.hpp"
#include "cdemo/store/etcd_client.hpp"
#include "cdemo/store/store.hpp"

// The store on an etcd v3 cluster (docs/store.md, "The etcd engine"). The same change
// logic as the SQLite engine (validation, idempotent requests, the conflict index,
// supersede/retract/revert) over keys of our own under a per-team prefix:
//   <prefix>head                   the head: our revision, next id, counters, identity
//   <prefix>v/<revision>           every version, written once (our revision, 20 digits)
//   <prefix>c/<id>/<version>       -> the version's revision (history)
//   <prefix>q/<inc>/<client>/<req> the idempotency record of a request
// Each commit is one etcd Txn guarded by a compare on the head's mod_revision, with
// the request records in the same Txn; the store's revisions are its own, contiguous,
// never etcd's. A change larger than one Txn claims the head, stages its versions in
// chunks that each compare on the claimed head, and becomes visible in one final head
// Txn. An unknown outcome is resolved by reading the head back. Not thread-safe: the
// service calls it from its commit thread.
namespace cdemo::store {

inline constexpr const char* kDefaultEtcdPrefix = "/cdemo/store/";

struct EtcdStoreOptions {
  etcd::ClientOptions client;
  std::string prefix = kDefaultEtcdPrefix;
  core::DecisionConfig decision;
  bool create_if_missing = true;
  bool read_only = false;
  // How long an unknown outcome may take to resolve (a leader election takes 1-2 s,
  // a request to a dead leader fails after ~7 s); past it the batch is answered retry
  // later without knowing, and the next commit reads the head again first.
  std::chrono::milliseconds resolve_timeout{30000};
  // etcd's defaults are 128 operations and 1.5 MiB per request; a little room kept.
  std::size_t max_txn_ops = 128;
  std::size_t max_txn_bytes = 1U << 20;
  // The most requests in one Txn (each adds a compare on its request key).
  std::size_t max_requests_per_txn = 40;
  void validate() const;  // throws std::invalid_argument naming the field
};

class EtcdStore final : public StorageEngine {
 public:
  [[nodiscard]] static Result<std::unique_ptr<EtcdStore>> open(const EtcdStoreOptions& options);
  ~EtcdStore() override;

  [[nodiscard]] std::string engine_name() const override { return "etcd"; }
  [[nodiscard]] std::string location() const override;
  [[nodiscard]] bool quorum_answers() const override { return client_->last_call_answered(); }
  [[nodiscard]] std::vector<ChangeOutcome> commit(
      const std::vector<ChangeRequest>& requests) override;
  // All of `requests` as one change, visible in one head Txn however many there are
  // (claimed head, staged chunks, request records copied after; see commit_chunked).
  [[nodiscard]] std::vector<ChangeOutcome> commit_as_one(
      const std::vector<ChangeRequest>& requests) override;
  [[nodiscard]] std::uint64_t revision() const override { return head_.revision; }
  [[nodiscard]] std::size_t live_count() const override {
    return head_.counters.live_action + head_.counters.live_dribble;
  }
  [[nodiscard]] bool read_only() const override { return options_.read_only; }
  [[nodiscard]] std::uint32_t store_id() const override { return head_.store_id; }
  [[nodiscard]] std::uint64_t store_uuid() const override { return head_.store_uuid; }
  [[nodiscard]] int schema_version() const override { return kSchemaVersion; }
  [[nodiscard]] const core::DecisionConfig& decision_config() const override {
    return options_.decision;
  }
  void each_newest_after(std::uint64_t after_revision,
                         const std::function<void(const core::Correction&)>& visit,
                         std::size_t limit = 0) const override;
  [[nodiscard]] std::vector<core::Correction> newest_after(std::uint64_t after_revision,
                                                           std::size_t limit = 0) const override;
  [[nodiscard]] Result<std::vector<core::Correction>> live_at(
      std::optional<std::uint64_t> revision = std::nullopt, std::size_t limit = 0) const override;
  [[nodiscard]] Result<std::vector<std::pair<std::uint64_t, std::uint64_t>>> live_conflict_pairs(
      const std::vector<std::uint64_t>& ids = {}) const override;
  [[nodiscard]] Result<std::vector<core::Correction>> history(std::uint64_t id) const override;
  [[nodiscard]] Result<std::vector<DiffEntry>> diff(std::uint64_t from,
                                                    std::uint64_t to) const override;
  [[nodiscard]] std::vector<std::pair<std::uint64_t, std::uint64_t>> conflict_pairs(
      const std::vector<core::Correction>& corrections) const override;
  [[nodiscard]] StoreStats stats() const override;
  [[nodiscard]] std::vector<std::string> check() const override;
  [[nodiscard]] Result<void> checkpoint(std::chrono::milliseconds busy_wait) override;
  [[nodiscard]] Result<void> probe_writable() override;
  Result<bool> refresh() override;
  // A watch on the head key from the revision after the head we last read: every put
  // of it that is not ours calls `changed`. When that revision is compacted, etcd
  // cancels the watch: `changed` is called too (refresh() reads our own log keys,
  // which compaction never removes) and the watch goes on from the compact revision.
  bool watch_others(std::function<void()> changed) override;
  // How many times the watch found its revision compacted (for tests and the log).
  [[nodiscard]] std::uint64_t watch_compactions() const { return watch_compactions_.load(); }
  void each_version(std::uint64_t after_revision,
                    const std::function<void(const StoredVersion&)>& visit) const override;
  void each_request(const std::function<void(const StoredRequest&)>& visit) const override;

  // Writes versions and request records exactly as given (migrate: ids, versions,
  // revisions, authors and teachers kept) into an empty store, in chunks, visible in
  // one final head Txn.
  [[nodiscard]] Result<void> append_migrated(const std::vector<StoredVersion>& versions,
                                             const std::vector<StoredRequest>& requests,
                                             std::uint32_t store_id, std::uint64_t store_uuid);
  [[nodiscard]] etcd::Client& client() { return *client_; }
  // Each member's answer (or error), for `status`.
  [[nodiscard]] std::vector<etcd::MemberStatus> members() const;

  struct Head;  // the decoded head key
  struct Batch;
  struct View;  // the change logic's view of a batch (change_logic.hpp)

 private:
  explicit EtcdStore(EtcdStoreOptions options);
  // The head's revision, for follow() to load the log up to.
  [[nodiscard]] Result<std::uint64_t> create_or_read_head();
  [[nodiscard]] Result<void> follow(std::uint64_t to_revision);
  [[nodiscard]] bool is_news(const etcd::WatchEvent& event);
  void apply_committed(const core::Correction& c);
  [[nodiscard]] Result<std::vector<StoredVersion>> read_log(std::uint64_t from,
                                                            std::uint64_t to) const;
  std::vector<ChangeOutcome> commit_group(const std::vector<ChangeRequest>& requests);
  // One attempt at a group: kOk when answered (committed or refused), else why not.
  enum class Attempt { kDone, kRetry, kGiveUp, kTooLarge };
  Attempt try_group(const std::vector<ChangeRequest>& requests, std::vector<ChangeOutcome>& out,
                    std::string& why);
  Attempt try_as_one(const std::vector<ChangeRequest>& requests, std::vector<ChangeOutcome>& out,
                     std::string& why);
  // The start of both: finish what a writer left pending, then plan the requests on our
  // head into `batch`. An attempt's answer when it ends there, nullopt when it writes.
  std::optional<Attempt> plan_batch(Batch& batch, const std::vector<ChangeRequest>& requests,
                                    std::vector<ChangeOutcome>& out, std::string& why);
  // write_chunked, then the in-memory view and the copy of the request records.
  Attempt commit_chunked(Batch& batch, std::string& why);
  Attempt write_chunked(Batch& batch, std::string& why);
  Attempt stage_records(const Batch& batch, std::int64_t claim_mod, std::string& why);
  [[nodiscard]] Result<void> finish_pending();
  [[nodiscard]] std::string staging_prefix(std::uint64_t nonce) const;
  // write_chunked's steps: claim the head (its mod_revision out), the chunks, the
  // final head Txn.
  Attempt claim_head(const Batch& batch, std::int64_t& claim_mod, std::string& why);
  bool write_chunks(const Batch& batch, std::int64_t claim_mod, std::string& why);
  Attempt write_final_head(Batch& batch, std::int64_t claim_mod, std::string& why);
  Attempt after_foreign_head(std::string& why);
  void plan(Batch& batch, const std::vector<ChangeRequest>& requests,
            std::vector<ChangeOutcome>& outcomes);
  std::vector<std::uint64_t> write_version(Batch& batch, core::Correction v);
  void undo(Batch& batch);
  void make_visible(Batch& batch);
  [[nodiscard]] const core::Correction* newest(const Batch& batch, std::uint64_t id) const;
  // Reads the head until a quorum answers or the resolve timeout passes.
  [[nodiscard]] Result<etcd::KeyValue> read_head_until_known() const;
  [[nodiscard]] std::string key(const char* kind, std::uint64_t n) const;
  [[nodiscard]] std::string version_key(std::uint64_t revision) const;
  [[nodiscard]] std::string history_key(std::uint64_t id, std::uint32_t version) const;
  [[nodiscard]] std::string request_key(const StoredRequest& r) const;
  [[nodiscard]] std::string head_key() const { return options_.prefix + "head"; }

  EtcdStoreOptions options_;
  std::unique_ptr<etcd::Client> client_;
  struct HeadState {
    std::uint64_t revision = 0;
    std::uint64_t next_id = 1;
    StoreCounters counters;
    std::uint32_t store_id = 0;
    std::uint64_t store_uuid = 0;
    std::int64_t created_ns = 0;
    std::uint64_t pending_nonce = 0;  // request records staged, not yet copied
  } head_;
  // etcd mod_revision of the head key as last read; atomic: the watch's thread reads
  // it to tell our own commits from the others'.
  std::atomic<std::int64_t> head_mod_{0};
  std::vector<core::Correction> newest_;  // by id - 1; revision 0: no such correction
  ConflictIndex index_;
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs_;  // conflicting live pairs
  // Our writer nonces are first_nonce_ + 1 .. nonce_seed_ (63 random bits to start, so
  // they never wrap): the watch tells our own head puts by them.
  std::uint64_t first_nonce_ = 0;
  std::atomic<std::uint64_t> nonce_seed_{0};
  [[nodiscard]] bool ours(std::uint64_t nonce) const {
    return nonce > first_nonce_ && nonce <= nonce_seed_.load();
  }
  // Request records this process wrote or was told of by a failed compare, so that
  // a repeat is answered without a round trip (bounded; cleared past 100k).
  std::unordered_map<std::string, StoredRequest> known_;
  std::atomic<std::uint64_t> watch_compactions_{0};
  std::unique_ptr<etcd::Watch> watch_;  // last member: stopped before the rest goes
};

}  // namespace cdemo::store
