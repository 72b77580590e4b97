#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/dds/participant.hpp"

// Client side of the corrections store (docs/store.md): submitting changes, following
// the live correction set, and watching the store's status. Every class here is
// thread-safe; each holds DDS readers/writers of the participant it is given, so it
// must be destroyed before that participant.
namespace cdemo::store_client {

struct SubmitOutcome {
  enum class Status { kCommitted, kDuplicate, kRejected, kTimeout };
  Status status = Status::kTimeout;
  std::uint64_t revision = 0;            // revision of the change (the original one for kDuplicate)
  std::uint64_t correction_id = 0;       // the correction added or changed
  std::string reason;                    // why it was rejected; empty otherwise
  std::vector<std::uint64_t> conflicts;  // live corrections this one conflicts with

  // Committed now or earlier: the change is durable in the store. kDuplicate can
  // answer a first call too, when a retry of it overtook the original reply.
  [[nodiscard]] bool accepted() const {
    return status == Status::kCommitted || status == Status::kDuplicate;
  }
};

[[nodiscard]] std::string_view to_string(SubmitOutcome::Status status);

struct ClientOptions {
  // An unanswered submission is sent again (same request id) after this, doubling up
  // to max_retry_interval: a reply lost, or the store not matched yet, costs one retry.
  std::chrono::milliseconds retry_interval{200};
  std::chrono::milliseconds max_retry_interval{1000};
  // Request ids count up from here. 0: from the wall clock in microseconds, so that
  // a restarted client with the same client id never reuses an id of its past life.
  std::uint64_t first_request_id = 0;

  void validate() const;  // throws std::invalid_argument naming the field
};

// Submits changes to the store and waits for the replies, matched by request id.
// Request ids are unique per client; an unanswered submission is retried with the
// SAME request id until answered or the timeout passes, which the store answers
// idempotently (kDuplicate with the original revision).
class StoreClient {
 public:
  // Throws std::invalid_argument for client_id 0 or an invalid config/options.
  StoreClient(dds::Participant& participant, std::uint32_t client_id,
              const core::DecisionConfig& config, ClientOptions options = {});
  ~StoreClient();
  StoreClient(const StoreClient&) = delete;
  StoreClient& operator=(const StoreClient&) = delete;

  [[nodiscard]] SubmitOutcome add(core::DecisionPoint point, const core::ObservedState& state,
                                  core::Choice choice, std::uint32_t author_robot,
                                  const std::string& teacher, std::chrono::milliseconds timeout);
  // A new action for the same state; target_revision (0: any) must be the target's
  // newest revision, so that two teachers do not overwrite each other unknowingly.
  [[nodiscard]] SubmitOutcome supersede(std::uint64_t id, core::Choice choice,
                                        const std::string& teacher,
                                        std::chrono::milliseconds timeout,
                                        std::uint64_t target_revision = 0);
  [[nodiscard]] SubmitOutcome retract(std::uint64_t id, const std::string& teacher,
                                      std::chrono::milliseconds timeout);
  // Makes the live set what it was at `to_revision`, as new revisions.
  [[nodiscard]] SubmitOutcome revert(std::uint64_t to_revision, const std::string& teacher,
                                     std::chrono::milliseconds timeout);

  // Fire-and-forget for robots: queued and retried in the background until the store
  // answers (across store restarts, as long as this object lives); never blocks.
  void add_async(core::DecisionPoint point, const core::ObservedState& state, core::Choice choice,
                 std::uint32_t author_robot, const std::string& teacher);
  // Asynchronous submissions not answered yet.
  [[nodiscard]] std::size_t pending() const;
  // Waits until pending() is 0; false on timeout.
  bool wait_idle(std::chrono::milliseconds timeout) const;

  // Lower level, for tools and tests: sends `submit` as it is (client_id is set to
  // ours; request_id is assigned when 0) and waits for the reply.
  [[nodiscard]] SubmitOutcome submit(cdemo::msg::CorrectionSubmit submit,
                                     std::chrono::milliseconds timeout);
  // The samples the calls above send (client and request ids left 0). Throw
  // std::invalid_argument for a teacher id longer than the IDL bound.
  [[nodiscard]] static cdemo::msg::CorrectionSubmit make_add(core::DecisionPoint point,
                                                             const core::ObservedState& state,
                                                             core::Choice choice,
                                                             std::uint32_t author_robot,
                                                             const std::string& teacher);
  // A change of what is stored: supersede (with a choice), retract or revert.
  [[nodiscard]] static cdemo::msg::CorrectionSubmit make_change(cdemo::msg::ChangeOp op,
                                                                std::uint64_t target_id,
                                                                std::uint64_t target_revision,
                                                                std::optional<core::Choice> choice,
                                                                const std::string& teacher);
  [[nodiscard]] std::uint64_t next_request_id();
  [[nodiscard]] std::uint32_t client_id() const { return client_id_; }
  // True once the store's submission reader has been discovered.
  bool wait_for_store(std::chrono::milliseconds timeout) const;

 private:
  // One condition variable per waiting call: a reply wakes only its own caller,
  // not every thread that waits on this client.
  struct Waiter {
    std::optional<SubmitOutcome> outcome;
    std::condition_variable answered;
  };
  struct AsyncEntry {
    cdemo::msg::CorrectionSubmit sample;
    std::chrono::steady_clock::time_point next_send;
    std::chrono::milliseconds interval;
  };
  void on_reply(const cdemo::msg::CorrectionReply& reply);
  void async_loop();

  std::uint32_t client_id_;
  core::DecisionConfig config_;
  ClientOptions options_;
  std::atomic<std::uint64_t> next_request_id_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::unordered_map<std::uint64_t, std::shared_ptr<Waiter>> waiting_;
  std::map<std::uint64_t, AsyncEntry> async_;  // by request id
  bool stopping_ = false;

  dds::Writer<cdemo::msg::CorrectionSubmitPubSubType> writer_;
  dds::Reader<cdemo::msg::CorrectionReplyPubSubType> reader_;
  std::thread async_thread_;
};

// The store's status as seen by a client.
class StoreStatusMonitor {
 public:
  explicit StoreStatusMonitor(dds::Participant& participant);
  StoreStatusMonitor(const StoreStatusMonitor&) = delete;
  StoreStatusMonitor& operator=(const StoreStatusMonitor&) = delete;

  // A status sample was received and its writer is within its liveliness lease.
  [[nodiscard]] bool reachable() const;
  [[nodiscard]] std::uint64_t revision() const;
  [[nodiscard]] std::uint32_t live_count() const;
  [[nodiscard]] std::uint32_t store_id() const;
  // "healthy", "degraded", "stopping" or "unknown".
  [[nodiscard]] std::string health() const;
  // Grows by one whenever a store writer becomes alive (a start or a restart).
  [[nodiscard]] std::uint64_t incarnations() const { return incarnations_.load(); }
  bool wait_reachable(std::chrono::milliseconds timeout) const;

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::optional<cdemo::msg::StoreStatus> last_;
  std::atomic<int> alive_{0};
  std::atomic<std::uint64_t> incarnations_{0};
  dds::Reader<cdemo::msg::StoreStatusPubSubType> reader_;
};

struct LiveSetOptions {
  // The cache file is rewritten at most this often while changes arrive.
  std::chrono::milliseconds cache_write_interval{200};
  // An unanswered catch-up request is sent again after this.
  std::chrono::milliseconds catch_up_retry{1000};
  void validate() const;
};

// The live correction set, following the store. A late joiner gets every correction
// (TRANSIENT_LOCAL history), changes arrive within milliseconds, and whenever a store
// comes up this set asks it to republish every change after revision(). With a cache
// path, the set is loaded from that file (a cdemo::formats corrections file holding
// the revision) at start and rewritten as it changes, so that a robot works with no
// store reachable. Bad samples are logged and dropped.
class LiveCorrectionSet : public core::CorrectionLookup {
 public:
  // cache_path empty: no cache. A bad entry of the cache is left out (logged); a cache
  // that cannot be read at all is ignored (logged). Either way the file as it was is
  // first copied to <cache>.rejected-<unix time>, so that rewriting the cache never
  // loses what it had; if that copy fails the cache is not written.
  LiveCorrectionSet(dds::Participant& participant, std::uint32_t client_id,
                    const core::DecisionConfig& config, std::string cache_path,
                    LiveSetOptions options = {});
  ~LiveCorrectionSet() override;
  LiveCorrectionSet(const LiveCorrectionSet&) = delete;
  LiveCorrectionSet& operator=(const LiveCorrectionSet&) = delete;

  [[nodiscard]] std::optional<core::Match> best_match(
      core::DecisionPoint point, const core::ObservedState& state) const override;
  // The newest store revision this set reflects.
  [[nodiscard]] std::uint64_t revision() const { return revision_.load(); }
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t size(core::DecisionPoint point) const;
  bool wait_for_revision(std::uint64_t revision, std::chrono::milliseconds timeout) const;
  // Live corrections, by id.
  [[nodiscard]] std::vector<core::Correction> snapshot() const;
  // Called (on a DDS thread) with every version applied, live or retracted.
  void on_change(std::function<void(const core::Correction&)> hook);
  // Writes the cache now (also done in the background and at destruction).
  [[nodiscard]] Result<void> flush_cache();
  // Catch-up requests answered by a store so far.
  [[nodiscard]] std::uint64_t catch_ups() const { return catch_ups_.load(); }
  [[nodiscard]] const StoreStatusMonitor& store_status() const { return status_; }

 private:
  void on_correction(const cdemo::msg::Correction& sample);
  void on_reply(const cdemo::msg::CorrectionReply& reply);
  void apply_locked(const core::Correction& correction);
  void load_cache();
  void background_loop();

  std::uint32_t client_id_;
  core::DecisionConfig config_;
  std::string cache_path_;
  LiveSetOptions options_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  mutable core::CorrectionDatabase db_;
  std::map<std::uint64_t, core::Correction> newest_;  // newest version seen per id
  std::atomic<std::uint64_t> revision_{0};
  std::function<void(const core::Correction&)> hook_;
  bool dirty_ = false;
  bool stopping_ = false;
  std::uint64_t catch_up_request_ = 0;  // outstanding catch-up request id, 0 if none
  std::atomic<std::uint64_t> catch_ups_{0};
  std::atomic<std::uint64_t> next_request_id_;

  StoreStatusMonitor status_;
  dds::Writer<cdemo::msg::CatchUpRequestPubSubType> catch_up_writer_;
  dds::Reader<cdemo::msg::CatchUpCorrectionPubSubType> catch_up_reader_;
  dds::Reader<cdemo::msg::CorrectionReplyPubSubType> reply_reader_;
  dds::Reader<cdemo::msg::CorrectionPubSubType> reader_;
  std::thread thread_;
};

}  // namespace cdemo::store_client
