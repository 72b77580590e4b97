#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "cdemo/core/result.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/store/store.hpp"
#include "cdemo/store_service/admission.hpp"

// The DDS face of the corrections store: submissions in, replies and committed
// corrections out, catch-up on request, and a status topic (docs/store.md).
namespace cdemo::store_service {

// Every dds::Reader decodes through dds::SafePubSubType (a malformed sample is
// refused with a log line, never thrown into the DDS thread); the aliases name it.
using SafeSubmitType = dds::SafePubSubType<cdemo::msg::CorrectionSubmitPubSubType>;
using SafeCatchUpType = dds::SafePubSubType<cdemo::msg::CatchUpRequestPubSubType>;

// The store's enumerations on the wire; an unknown wire value gets an Error.
[[nodiscard]] Result<store::ChangeOp> from_msg(cdemo::msg::ChangeOp op);
[[nodiscard]] cdemo::msg::ChangeOp to_msg(store::ChangeOp op);
// kRetryLater (a storage error: nothing committed) is REPLY_RETRY_LATER.
[[nodiscard]] cdemo::msg::ReplyStatus to_msg(store::ChangeOutcome::Status status);

// Turns a wire sample into a change request. Checked here: the enumerations (an
// unknown op, point or action) and an add's state (dds::from_msg, with `config`);
// store::validate_request checks the rest.
[[nodiscard]] Result<store::ChangeRequest> from_msg(const cdemo::msg::CorrectionSubmit& sample,
                                                    const core::DecisionConfig& config);
// Which topic a CorrectionSubmit came on. Retract and revert are teacher-only: DDS
// Security grants cdemo/teacher_command to teacher identities alone, and a robot may
// publish only cdemo/correction_submit, so the store takes them from the first only.
enum class SubmitChannel { kSubmissions, kTeacherCommands };
// Why `op` is refused on `channel`, or nullopt when it is accepted there: every op on
// the teacher commands, add and supersede on the submissions.
[[nodiscard]] std::optional<Error> refusal(cdemo::msg::ChangeOp op, SubmitChannel channel);

[[nodiscard]] cdemo::msg::CorrectionReply to_reply(std::uint32_t client_id,
                                                   std::uint64_t request_id,
                                                   std::uint64_t incarnation,
                                                   const store::ChangeOutcome& outcome);

struct ServiceOptions {
  std::size_t max_batch = 2048;  // submissions per transaction at most
  std::chrono::milliseconds status_period{500};
  // A catch-up answers with at most this many versions, then says "more": one
  // page always fits the command writer's history (4096), so none is overwritten
  // before the client has it, and one request cannot make the store send millions.
  std::size_t catch_up_page = 1000;
  // Other gateways' commits (etcd): followed as the engine's watch reports them, and
  // polled as a safety net every `follow_poll_period`. Without the watch (or with an
  // engine that cannot watch) the poll is every status_period / 5, as before issue 23's
  // watch: store_follow_bench compares the two.
  bool follow_by_watch = true;
  std::chrono::milliseconds follow_poll_period{2000};
  AdmissionOptions admission;
  void validate() const;  // throws std::invalid_argument naming the field
};

struct ServiceCounters {
  std::uint64_t submissions = 0;
  std::uint64_t committed = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t rejected = 0;
  std::uint64_t batches = 0;
  std::uint64_t catch_ups = 0;
  std::uint64_t storage_errors = 0;
  std::uint64_t refused = 0;          // not queued: over a writer's rate or quota
  std::uint64_t largest_batch = 0;    // submissions in the largest transaction
  std::uint64_t commit_ns_total = 0;  // time inside the store's transactions
  std::uint64_t reply_ns_total = 0;   // time publishing versions and replies
  // The store as of the last batch, copied by the commit thread (which alone touches
  // the store), so other threads never read the store itself.
  std::uint64_t revision = 0;
  std::uint64_t live = 0;
};

// Runs a commit thread that drains every queued submission into one transaction
// (group commit), then publishes the new versions and the replies. The corrections
// stream keeps no history, so nothing is republished at start (clients catch up).
class StoreService {
 public:
  StoreService(dds::Participant& participant, store::StorageEngine& store,
               ServiceOptions options = {});
  ~StoreService();
  StoreService(const StoreService&) = delete;
  StoreService& operator=(const StoreService&) = delete;

  [[nodiscard]] ServiceCounters counters() const;
  // Publishes a final STORE_STOPPING status and stops the commit thread.
  void stop();

 private:
  struct Submission {
    std::uint32_t client_id = 0;
    std::uint64_t request_id = 0;
    std::uint64_t incarnation = 0;
    Result<store::ChangeRequest> request;
  };
  struct CatchUp {
    std::uint32_t client_id = 0;
    std::uint64_t request_id = 0;
    std::uint64_t incarnation = 0;
    std::uint64_t from_revision = 0;
  };
  using Item = std::variant<Submission, CatchUp>;

  struct StatusClock {
    std::chrono::steady_clock::time_point last;    // last status published
    std::uint64_t revision = 0;                    // the revision it told
    std::chrono::steady_clock::time_point probed;  // last storage probe
  };

  // Queues `item` if its writer is within its limits; otherwise answers (at a
  // bounded rate) "retry later" with the reason.
  // Who a reply goes to: the ids of the request it answers.
  struct Addressee {
    std::uint32_t client_id = 0;
    std::uint64_t request_id = 0;
    std::uint64_t incarnation = 0;
  };
  // `make()` converts the sample; it runs only for an admitted request.
  template <typename MakeItem>
  void enqueue(const WriterId& writer, RequestKind kind, const Addressee& from, MakeItem&& make);
  // A CorrectionSubmit from `channel`, as an admitted item (refused ops are answered
  // REJECTED with the reason, like any invalid submission).
  void on_submit(const cdemo::msg::CorrectionSubmit& s,
                 const eprosima::fastdds::dds::SampleInfo& info, SubmitChannel channel);
  void refuse(const Addressee& to, Admission why);
  // The commit thread: announce the store, then serve the queue in batches.
  void run();
  void announce_start();
  [[nodiscard]] ServiceCounters serve(const std::vector<Item>& items);
  void commit_and_reply(const std::vector<store::ChangeRequest>& requests, ServiceCounters& delta);
  static void count(const store::ChangeOutcome& out, const store::ChangeRequest& request,
                    ServiceCounters& delta);
  void answer_catch_up(const CatchUp& c, ServiceCounters& delta);
  void follow_others();
  bool start_watching();
  void report_status(const ServiceCounters& delta, StatusClock& clock);
  void add_locked(const ServiceCounters& delta);
  void publish_status(cdemo::msg::StoreHealth health);
  void set_unhealthy(const std::string& reason);
  void set_healthy(const char* how);
  void publish(const core::Correction& correction);
  // The sample of a version, with this store's store_uuid.
  [[nodiscard]] cdemo::msg::Correction versioned_msg(const core::Correction& correction) const;

  store::StorageEngine& store_;
  ServiceOptions options_;
  std::chrono::steady_clock::time_point started_;
  std::string gateway_name_;  // StoreStatus.gateway

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  FairQueue<Item> queue_;
  std::uint64_t refused_since_report_ = 0;
  bool stopping_ = false;
  bool others_committed_ = false;                 // the engine's watch saw another gateway's commit
  std::atomic<std::uint64_t> known_revision_{0};  // the store's, for DDS-thread replies
  ServiceCounters counters_;
  // Commit thread only.
  bool unhealthy_ = false;
  bool reported_unhealthy_ = false;
  std::string unhealthy_reason_;

  dds::Writer<cdemo::msg::CorrectionPubSubType> corrections_;
  dds::Writer<cdemo::msg::CorrectionReplyPubSubType> replies_;
  dds::Writer<cdemo::msg::CatchUpCorrectionPubSubType> catch_up_corrections_;
  dds::Writer<cdemo::msg::StoreStatusPubSubType> status_;
  dds::Reader<SafeSubmitType> submissions_;
  dds::Reader<SafeSubmitType> teacher_commands_;
  dds::Reader<SafeCatchUpType> catch_ups_;
  std::thread thread_;
};

}  // namespace cdemo::store_service
