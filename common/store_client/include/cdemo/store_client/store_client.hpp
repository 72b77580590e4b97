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
#include <set>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "cdemo/core/approvals.hpp"
#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/core/types.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/store_client/outbox.hpp"

// Client side of the corrections store (docs/store.md): submitting changes, following
// the live correction set, and watching the store's status. Every class here is
// thread-safe; each holds DDS readers/writers of the participant it is given, so it
// must be destroyed before that participant.
namespace cdemo::store_client {

struct SubmitOutcome {
  // kRetryLater: the store could not commit (storage error, disk nearly full); nothing
  // was stored and the same request may be sent again. submit() retries it until its
  // deadline and add_async() until answered otherwise.
  enum class Status { kCommitted, kDuplicate, kRejected, kTimeout, kRetryLater };
  Status status = Status::kTimeout;
  std::uint64_t revision = 0;            // revision of the change (the original one for kDuplicate)
  std::uint64_t correction_id = 0;       // the correction added or changed
  std::string reason;                    // why it was rejected or is to be retried
  std::vector<std::uint64_t> conflicts;  // live corrections this one conflicts with

  // Committed now or earlier: the change is durable in the store. kDuplicate can
  // answer a first call too, when a retry of it overtook the original reply.
  [[nodiscard]] bool accepted() const {
    return status == Status::kCommitted || status == Status::kDuplicate;
  }
};

[[nodiscard]] std::string_view to_string(SubmitOutcome::Status status);

// Where a client reads wall-clock time. Nothing that identifies a request is drawn
// from it, so a clock that steps back (a Nao without a real-time clock) changes no id.
class WallClock {
 public:
  virtual ~WallClock() = default;
  [[nodiscard]] virtual std::int64_t now_ns() const = 0;
};

struct ClientOptions {
  // An unanswered submission is sent again (same request id) after this, doubling up
  // to max_retry_interval: a reply lost, or the store not matched yet, costs one retry.
  std::chrono::milliseconds retry_interval{200};
  std::chrono::milliseconds max_retry_interval{1000};
  // Request ids count up from here within this client's incarnation (0: from 1).
  // They need not differ from a past life's: the incarnation does (docs/topics.md,
  // "Identities").
  std::uint64_t first_request_id = 0;
  // This client's incarnation; 0: a random one (dds::random_incarnation).
  std::uint64_t incarnation = 0;
  // add_async journals every submission here, fsync'd, before it is sent, and
  // resubmits what an earlier run left pending (Outbox). Empty: memory only.
  std::string outbox_path;
  // The wall clock the client reads (the time an outbox entry was queued); tests
  // inject one that steps back. Null: the system clock.
  std::shared_ptr<const WallClock> clock;
  // Create the writer of cdemo/teacher_command (supersede, retract, revert) at once, so that the
  // store has matched it before the first one. Without it, the first retract or
  // revert creates it. Under DDS Security only a teacher identity may (docs/security.md).
  bool teacher_commands = false;

  void validate() const;  // throws std::invalid_argument naming the field
};

// Submits changes to the store and waits for the replies, matched by (incarnation,
// request_id). An unanswered submission is retried with the SAME ids until answered
// or the timeout passes, which the store answers idempotently (kDuplicate with the
// original revision). client_id is only the reply address (first-member filter).
class StoreClient {
 public:
  // Throws std::invalid_argument for client_id 0 or an invalid config/options, and
  // std::runtime_error for an outbox that cannot be opened.
  StoreClient(dds::Participant& participant, std::uint32_t client_id,
              const core::DecisionConfig& config, ClientOptions options = {});
  ~StoreClient();
  StoreClient(const StoreClient&) = delete;
  StoreClient& operator=(const StoreClient&) = delete;

  // `kind`: a correction, or (beyond the paper) the teacher's approval of `choice` in
  // `state`, kept by the store as its own kind (docs/store.md, "Approvals").
  [[nodiscard]] SubmitOutcome add(core::DecisionPoint point, const core::ObservedState& state,
                                  core::Choice choice, std::uint32_t author_robot,
                                  const std::string& teacher, std::chrono::milliseconds timeout,
                                  core::CorrectionKind kind = core::CorrectionKind::kCorrection);
  // A new action for the same state; target_revision (0: any) must be the target's
  // newest revision, so that two teachers do not overwrite each other unknowingly.
  [[nodiscard]] SubmitOutcome supersede(std::uint64_t id, core::Choice choice,
                                        const std::string& teacher,
                                        std::chrono::milliseconds timeout,
                                        std::uint64_t target_revision = 0);
  // Supersede, retract and revert go on cdemo/teacher_command, additions on
  // cdemo/correction_submit (a robot submits additions only). Throw std::runtime_error when the
  // teacher-command writer cannot be created (under DDS Security: not a teacher identity).
  [[nodiscard]] SubmitOutcome retract(std::uint64_t id, const std::string& teacher,
                                      std::chrono::milliseconds timeout);
  // Makes the live set what it was at `to_revision`, as new revisions.
  [[nodiscard]] SubmitOutcome revert(std::uint64_t to_revision, const std::string& teacher,
                                     std::chrono::milliseconds timeout);

  // Fire-and-forget for robots: queued and retried in the background until the store
  // answers (across store restarts, as long as this object lives; with an outbox,
  // across restarts of the robot too). Blocks only for the outbox's fsync: when it
  // returns, the submission is on disk.
  void add_async(core::DecisionPoint point, const core::ObservedState& state, core::Choice choice,
                 std::uint32_t author_robot, const std::string& teacher,
                 core::CorrectionKind kind = core::CorrectionKind::kCorrection);
  // Asynchronous submissions not answered yet (with an outbox: also those of
  // earlier runs, which are resubmitted under their original ids).
  [[nodiscard]] std::size_t pending() const;
  // Waits until pending() is 0; false on timeout.
  bool wait_idle(std::chrono::milliseconds timeout) const;

  // Lower level, for tools and tests: sends `submit` as it is (client_id is set to
  // ours; request_id is assigned when 0, incarnation set to ours when 0) and waits
  // for the reply. The op picks the topic, as above.
  [[nodiscard]] SubmitOutcome submit(cdemo::msg::CorrectionSubmit submit,
                                     std::chrono::milliseconds timeout);
  // The samples the calls above send (client and request ids left 0). Throw
  // std::invalid_argument for a teacher id longer than the IDL bound.
  [[nodiscard]] static cdemo::msg::CorrectionSubmit make_add(
      core::DecisionPoint point, const core::ObservedState& state, core::Choice choice,
      std::uint32_t author_robot, const std::string& teacher,
      core::CorrectionKind kind = core::CorrectionKind::kCorrection);
  // A change of what is stored: supersede (with a choice), retract or revert.
  [[nodiscard]] static cdemo::msg::CorrectionSubmit make_change(cdemo::msg::ChangeOp op,
                                                                std::uint64_t target_id,
                                                                std::uint64_t target_revision,
                                                                std::optional<core::Choice> choice,
                                                                const std::string& teacher);
  [[nodiscard]] std::uint64_t next_request_id();
  [[nodiscard]] std::uint32_t client_id() const { return client_id_; }
  [[nodiscard]] std::uint64_t incarnation() const { return incarnation_; }
  // True once the store's submission reader (and teacher-command reader, when that
  // writer exists) has been discovered.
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
  using RequestKey = std::pair<std::uint64_t, std::uint64_t>;  // (incarnation, request_id)
  void on_reply(const cdemo::msg::CorrectionReply& reply);
  void on_async_reply(const cdemo::msg::CorrectionReply& reply);
  void resubmit_outbox();
  void async_loop();
  // The writer for `op`'s topic; creates the teacher-command writer on first use.
  dds::Writer<cdemo::msg::CorrectionSubmitPubSubType>& writer_for(cdemo::msg::ChangeOp op);

  std::uint32_t client_id_;
  std::uint64_t incarnation_;
  core::DecisionConfig config_;
  ClientOptions options_;
  std::atomic<std::uint64_t> next_request_id_;
  std::optional<Outbox> outbox_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<RequestKey, std::shared_ptr<Waiter>> waiting_;
  std::map<RequestKey, AsyncEntry> async_;
  // Answered entries whose "done" line the async thread is to journal: the fdatasync
  // runs there, not on the DDS listener thread under mutex_ (issue 26: each
  // acknowledgement stalled the receive thread and every submit() waiter).
  std::vector<std::pair<RequestKey, std::string>> to_journal_;
  std::size_t journaling_ = 0;  // taken from to_journal_, not yet on disk
  bool stopping_ = false;
  void journal_done(const std::vector<std::pair<RequestKey, std::string>>& answered);

  dds::Participant& participant_;
  dds::Writer<cdemo::msg::CorrectionSubmitPubSubType> writer_;
  mutable std::mutex teacher_writer_mutex_;
  std::unique_ptr<dds::Writer<cdemo::msg::CorrectionSubmitPubSubType>> teacher_writer_;
  dds::Reader<cdemo::msg::CorrectionReplyPubSubType> reader_;
  std::thread async_thread_;
};

// The store's status as seen by a client.
class StoreStatusMonitor {
 public:
  explicit StoreStatusMonitor(dds::Participant& participant);
  StoreStatusMonitor(const StoreStatusMonitor&) = delete;
  StoreStatusMonitor& operator=(const StoreStatusMonitor&) = delete;

  // A status sample arrived within the last kStatusFreshness and its writer is
  // within its liveliness lease. The sample's age is needed as well: Fast DDS 2.9
  // asserts the liveliness of every remote AUTOMATIC writer whenever any remote
  // participant asserts its own (LivelinessManager::assert_liveliness(kind) has no
  // participant scope), so with another process that has a status writer on the
  // network (a robot_agent's RobotStatus), a frozen or cut-off store stays "alive".
  [[nodiscard]] bool reachable() const;
  // The store publishes its status every 500 ms; this is the 3 s liveliness lease.
  static constexpr std::chrono::milliseconds kStatusFreshness{3000};
  [[nodiscard]] std::uint64_t revision() const;
  [[nodiscard]] std::uint32_t live_count() const;
  [[nodiscard]] std::uint32_t store_id() const;
  // The database's identity (StoreStatus.store_uuid); 0 before a status or from an
  // older store.
  [[nodiscard]] std::uint64_t store_uuid() const;
  // "healthy", "degraded", "stopping", "unhealthy" or "unknown".
  [[nodiscard]] std::string health() const;
  // Why the store is unhealthy (StoreStatus.reason); empty otherwise.
  [[nodiscard]] std::string reason() const;
  // Where it stores (StoreStatus.engine, .location, .quorum, .gateway): "" and true
  // before a status or from an older store.
  [[nodiscard]] std::string engine() const;
  [[nodiscard]] std::string location() const;
  [[nodiscard]] bool quorum() const;
  [[nodiscard]] std::string gateway() const;
  // Grows by one whenever a store becomes reachable (a start, a restart, or heard
  // again after a silence).
  [[nodiscard]] std::uint64_t incarnations() const { return incarnations_.load(); }
  bool wait_reachable(std::chrono::milliseconds timeout) const;

 private:
  [[nodiscard]] bool fresh_locked() const;
  void on_status(const cdemo::msg::StoreStatus& status,
                 const eprosima::fastrtps::rtps::InstanceHandle_t& writer);

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::optional<cdemo::msg::StoreStatus> last_;
  eprosima::fastrtps::rtps::InstanceHandle_t last_writer_;
  std::chrono::steady_clock::time_point last_received_;
  bool lost_ = false;  // liveliness reported lost since the last sample
  std::atomic<std::uint64_t> incarnations_{0};
  dds::Reader<cdemo::msg::StoreStatusPubSubType> reader_;
};

struct LiveSetOptions {
  // The cache file is rewritten at most this often while changes arrive.
  std::chrono::milliseconds cache_write_interval{200};
  // An unanswered catch-up request is sent again after this.
  std::chrono::milliseconds catch_up_retry{1000};
  // A revision missing this long (a later one arrived, or the store's status is ahead)
  // makes the set ask for a catch-up from revision(). The corrections topic keeps only
  // the newest samples for a slow reader, so a gap is normal under load; the status
  // comes every 500 ms, so a shorter grace would ask for what is still on its way.
  std::chrono::milliseconds gap_grace{1000};
  void validate() const;
};

// The live correction set, following the store. Changes arrive within milliseconds on
// the corrections topic, which holds no history for late joiners (docs/topics.md):
// whenever a store comes up, and whenever a revision is missing (a gap in the
// contiguous store revisions, or the store's status ahead of this set for longer than
// gap_grace), this set asks the store for every change after revision(). With a cache
// path, the set is loaded from that file (a cdemo::formats corrections file holding
// the revision and the store's store_uuid) at start and rewritten as it changes, so
// that a robot works with no store reachable. The cache belongs to one database: on
// meeting a store with another identity (or a cache of unknown identity), the set
// drops what it holds and catches up from revision 0, so the store's set wins.
// Versions from another store than the one followed are dropped. Bad samples are
// logged and dropped. One thread (the background one) writes the cache.
class LiveCorrectionSet : public core::CorrectionLookup {
 public:
  // cache_path empty: no cache. A bad entry of the cache is left out (logged); a cache
  // that cannot be read at all is ignored (logged). Either way the file as it was is
  // first copied to <cache>.rejected-<unix time>, so that rewriting the cache never
  // loses what it had; if that copy fails the cache is not written.
  // client_id is the reply address (any non-zero value; dds::random_client_id).
  LiveCorrectionSet(dds::Participant& participant, std::uint32_t client_id,
                    const core::DecisionConfig& config, std::string cache_path,
                    LiveSetOptions options = {});
  ~LiveCorrectionSet() override;
  LiveCorrectionSet(const LiveCorrectionSet&) = delete;
  LiveCorrectionSet& operator=(const LiveCorrectionSet&) = delete;

  [[nodiscard]] std::optional<core::Match> best_match(
      core::DecisionPoint point, const core::ObservedState& state) const override;
  // The store revision this set reflects in full: every change up to it is applied.
  // Changes after it may be applied too (they arrived ahead of a missing one).
  [[nodiscard]] std::uint64_t revision() const { return revision_.load(); }
  // The identity of the store whose set this is; 0 while unknown.
  [[nodiscard]] std::uint64_t store_uuid() const;
  // Live corrections; approvals are not counted.
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] std::size_t size(core::DecisionPoint point) const;
  // Beyond the paper: the store's live approvals (docs/store.md, "Approvals"), caught
  // up and followed like the corrections, for the approval veto (core/approvals.hpp).
  // best_match() above never sees them. The lookup lives as long as this set.
  [[nodiscard]] const core::ApprovalLookup& approvals() const { return approvals_; }
  [[nodiscard]] std::size_t approval_count() const;
  bool wait_for_revision(std::uint64_t revision, std::chrono::milliseconds timeout) const;
  // Asks the store for its revision now (a catch-up from revision()) and waits until
  // every change up to the revision it answers is applied here, so that afterwards this
  // set holds at least what the store had committed when this was called (the
  // reproducible ask mode: docs/algorithms.md). Unlike a catch-up on a gap, the reply
  // alone does not advance revision(): the versions must have arrived. False on timeout.
  bool sync_with_store(std::chrono::milliseconds timeout);
  // Live corrections, by id (approvals left out).
  [[nodiscard]] std::vector<core::Correction> snapshot() const;
  // Called (on a DDS thread) with every correction version applied, live or retracted
  // (approvals' versions are not corrections and do not call it).
  void on_change(std::function<void(const core::Correction&)> hook);
  // Has the background thread write the cache now and waits for it (at most 10 s).
  [[nodiscard]] Result<void> flush_cache();
  // Catch-up requests answered by a store so far.
  [[nodiscard]] std::uint64_t catch_ups() const { return catch_ups_.load(); }
  [[nodiscard]] const StoreStatusMonitor& store_status() const { return status_; }

 private:
  void on_correction(const cdemo::msg::Correction& sample);
  void on_reply(const cdemo::msg::CorrectionReply& reply);
  void load_cache();
  // False (logged) when the version cannot be applied; it is then not remembered,
  // so that a later copy of it is applied.
  bool apply_locked(const core::Correction& correction);
  // Whether a version committed in store `uuid` belongs to the set held.
  bool accepts_version_locked(std::uint64_t uuid);
  // The status names the store now serving: if it is not the one whose set is held
  // (or that set's store is unknown), drop the set and catch up from revision 0.
  void follow_store_locked(std::uint64_t uuid);
  // Records that store revision `revision` is known here, advancing revision_ over
  // every contiguous one.
  void note_revision_locked(std::uint64_t revision);
  // Moves revision_ over the revisions in ahead_ that now follow it.
  void absorb_ahead_locked();
  // Whether a revision has been missing for longer than gap_grace.
  bool gap_overdue_locked(std::chrono::steady_clock::time_point now);
  // for_sync: this request answers sync_with_store's latest call.
  void send_catch_up_locked(std::unique_lock<std::mutex>& lock, bool for_sync = false);
  void write_cache_locked(std::unique_lock<std::mutex>& lock);
  void background_loop();

  std::uint32_t client_id_;
  std::uint64_t incarnation_;
  core::DecisionConfig config_;
  std::string cache_path_;
  LiveSetOptions options_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  mutable core::CorrectionDatabase db_;
  core::ApprovalDatabase approvals_db_;
  // approvals(): the approvals under mutex_.
  class Approvals : public core::ApprovalLookup {
   public:
    explicit Approvals(const LiveCorrectionSet& set) : set_(set) {}
    [[nodiscard]] std::optional<core::Match> nearest_disagreeing(
        core::DecisionPoint point, const core::ObservedState& state,
        const core::Choice& choice) const override;

   private:
    const LiveCorrectionSet& set_;
  };
  Approvals approvals_;
  std::map<std::uint64_t, core::Correction> newest_;  // newest version applied per id
  std::atomic<std::uint64_t> revision_{0};  // contiguous: every revision up to it is known
  std::set<std::uint64_t> ahead_;           // known revisions above revision_ + 1
  static constexpr std::size_t kMaxAhead = 65536;
  std::optional<std::chrono::steady_clock::time_point> gap_since_;  // when a gap was seen
  std::uint64_t store_uuid_ = 0;  // the store newest_ belongs to; 0: unknown
  std::function<void(const core::Correction&)> hook_;
  bool dirty_ = false;
  bool stopping_ = false;
  bool catch_up_from_zero_ = false;  // the store changed: ask for everything
  std::uint64_t flush_requested_ = 0;
  std::uint64_t flush_done_ = 0;
  std::optional<Error> last_write_error_;
  std::uint64_t catch_up_request_ = 0;    // outstanding catch-up request id, 0 if none
  bool catch_up_more_ = false;            // the last reply was one page of several
  std::uint64_t catch_up_next_from_ = 0;  // where the next page starts
  std::chrono::steady_clock::time_point catch_up_sent_;
  std::atomic<std::uint64_t> catch_ups_{0};
  // sync_with_store: calls are numbered (tickets); a catch-up sent after a call answers
  // it. A sync's reply sets sync_target_, which revision_ must then reach.
  std::uint64_t sync_asked_ = 0;    // tickets handed out
  std::uint64_t sync_sent_ = 0;     // the newest ticket a request was sent for
  std::uint64_t sync_done_ = 0;     // the newest ticket answered
  std::uint64_t sync_request_ = 0;  // the outstanding sync catch-up, 0 if none
  bool sync_paging_ = false;        // the sync's reply was one page of several
  std::uint64_t sync_target_ = 0;   // the store's revision as the last sync found it
  std::atomic<std::uint64_t> next_request_id_{1};

  StoreStatusMonitor status_;
  dds::Writer<cdemo::msg::CatchUpRequestPubSubType> catch_up_writer_;
  dds::Reader<cdemo::msg::CatchUpCorrectionPubSubType> catch_up_reader_;
  dds::Reader<cdemo::msg::CorrectionReplyPubSubType> reply_reader_;
  dds::Reader<cdemo::msg::CorrectionPubSubType> reader_;
  std::thread thread_;
};

}  // namespace cdemo::store_client
