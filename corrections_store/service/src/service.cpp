#include "cdemo/store_service/service.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <utility>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"

namespace cdemo::store_service {

using namespace std::chrono_literals;
namespace {

std::uint64_t elapsed_ns(std::chrono::steady_clock::time_point from,
                         std::chrono::steady_clock::time_point to) {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(to - from).count());
}

}  // namespace

namespace {

// The one table between the wire's operations and the store's.
constexpr std::array<std::pair<msg::ChangeOp, store::ChangeOp>, 4> kOps{{
    {msg::OP_ADD, store::ChangeOp::kAdd},
    {msg::OP_SUPERSEDE, store::ChangeOp::kSupersede},
    {msg::OP_RETRACT, store::ChangeOp::kRetract},
    {msg::OP_REVERT, store::ChangeOp::kRevert},
}};

}  // namespace

Result<store::ChangeOp> from_msg(msg::ChangeOp op) {
  for (const auto& [wire, ours] : kOps) {
    if (wire == op) return ours;
  }
  return Error{"op: unknown operation " + std::to_string(static_cast<int>(op))};
}

msg::ChangeOp to_msg(store::ChangeOp op) {
  for (const auto& [wire, ours] : kOps) {
    if (ours == op) return wire;
  }
  return msg::OP_ADD;  // not reached: kOps names every ChangeOp
}

msg::ReplyStatus to_msg(store::ChangeOutcome::Status status) {
  if (status == store::ChangeOutcome::Status::kCommitted) return msg::REPLY_COMMITTED;
  if (status == store::ChangeOutcome::Status::kDuplicate) return msg::REPLY_DUPLICATE;
  if (status == store::ChangeOutcome::Status::kRetryLater) return msg::REPLY_RETRY_LATER;
  return msg::REPLY_REJECTED;
}

Result<store::ChangeRequest> from_msg(const msg::CorrectionSubmit& s,
                                      const core::DecisionConfig& config) {
  store::ChangeRequest r;
  r.client_id = s.client_id();
  r.request_id = s.request_id();
  r.incarnation = s.incarnation();
  auto op = from_msg(s.op());
  if (!op) return op.error();
  r.op = op.value();
  r.target_id = s.target_id();
  r.target_revision = s.target_revision();
  // The store keeps ids and revisions in SQLite's signed 64 bits.
  constexpr auto kMaxStored = static_cast<std::uint64_t>(INT64_MAX);
  if (r.target_id > kMaxStored || r.target_revision > kMaxStored) {
    return Error{std::string(r.target_id > kMaxStored ? "target_id" : "target_revision") +
                 ": must be in [0, " + std::to_string(kMaxStored) + "], got " +
                 std::to_string(std::max(r.target_id, r.target_revision))};
  }
  if (r.op == store::ChangeOp::kAdd) {
    auto point = dds::from_msg(s.point());
    if (!point) return Error{"point: " + point.error().message};
    r.point = point.value();
    auto state = dds::from_msg(s.state(), config);
    if (!state) return Error{"state." + state.error().message};
    r.state = std::move(state).value();
    auto kind = dds::from_msg(s.kind());
    if (!kind) return Error{"kind: " + kind.error().message};
    r.kind = kind.value();
  }
  if (r.op == store::ChangeOp::kAdd || r.op == store::ChangeOp::kSupersede) {
    auto action = dds::from_msg(s.choice().action());
    if (!action) return Error{"choice.action: " + action.error().message};
    r.choice.action = action.value();
    r.choice.slot = s.choice().slot();
  }
  r.author_robot = s.author_robot();
  r.teacher = s.teacher_id();
  return r;
}

// A robot submits additions only: supersede, retract and revert change what a teacher
// taught, so they come on the teacher topic, which only teacher identities may publish
// under DDS Security (deploy/security/make-certs.sh). Issue 26: a robot's supersede of
// a teacher's correction was committed.
std::optional<Error> refusal(msg::ChangeOp op, SubmitChannel channel) {
  if (channel == SubmitChannel::kTeacherCommands) return std::nullopt;
  if (op == msg::OP_ADD) return std::nullopt;
  const char* name = op == msg::OP_RETRACT     ? "retract"
                     : op == msg::OP_REVERT    ? "revert"
                     : op == msg::OP_SUPERSEDE ? "supersede"
                                               : "this operation";
  return Error{std::string(name) + " is a teacher command: send it on " +
               dds::kTeacherCommandTopic + ", not " + dds::kCorrectionSubmitTopic};
}

msg::CorrectionReply to_reply(std::uint32_t client_id, std::uint64_t request_id,
                              std::uint64_t incarnation, const store::ChangeOutcome& outcome) {
  msg::CorrectionReply reply;
  reply.client_id(client_id);
  reply.request_id(request_id);
  reply.incarnation(incarnation);
  reply.status(to_msg(outcome.status));
  reply.revision(outcome.revision);
  reply.correction_id(outcome.correction_id);
  reply.reason(outcome.reason.substr(0, dds::kMaxReasonLength));
  std::vector<std::uint64_t> conflicts = outcome.conflicts;
  if (conflicts.size() > 32) conflicts.resize(32);  // the IDL bound; the rest show in `list`
  reply.conflicts(conflicts);
  return reply;
}

void ServiceOptions::validate() const {
  if (max_batch == 0) throw std::invalid_argument("max_batch must be positive");
  if (status_period.count() <= 0) throw std::invalid_argument("status_period must be positive");
  if (follow_poll_period.count() <= 0) {
    throw std::invalid_argument("follow_poll_period must be positive");
  }
  if (catch_up_page == 0 || catch_up_page > 4096) {
    // 4096: the command writer's history depth (deploy/qos/cdemo_qos.xml).
    throw std::invalid_argument("catch_up_page must be in [1, 4096]");
  }
  admission.validate();
}

namespace {

WriterId writer_of(const eprosima::fastdds::dds::SampleInfo& info) {
  WriterId id{};
  for (std::size_t i = 0; i < id.size(); ++i) id[i] = info.publication_handle.value[i];
  return id;
}

}  // namespace

template <typename MakeItem>
void StoreService::enqueue(const WriterId& writer, RequestKind kind, const Addressee& from,
                           MakeItem&& make) {
  AdmissionVerdict verdict;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;  // no reply: the client retries with the next store
    verdict = queue_.push_made(writer, kind, make, std::chrono::steady_clock::now());
    if (verdict.admission != Admission::kQueued) {
      ++counters_.refused;
      ++refused_since_report_;
    }
  }
  if (verdict.admission == Admission::kQueued) {
    wake_.notify_one();
  } else if (verdict.answer) {
    refuse(from, verdict.admission);
  }
}

namespace {

// This gateway in StoreStatus.gateway: "<host>/<pid>", cut to the IDL's 64.
std::string this_gateway() {
  std::array<char, 256> host{};
  if (gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  return (std::string(host.data()) + "/" + std::to_string(getpid())).substr(0, 64);
}

}  // namespace

StoreService::StoreService(dds::Participant& participant, store::StorageEngine& store,
                           ServiceOptions options)
    : store_(store),
      options_(options),
      started_(std::chrono::steady_clock::now()),
      gateway_name_(this_gateway()),
      queue_((options.validate(), options.admission)),
      corrections_(participant, dds::kCorrectionsTopic, dds::kCorrectionsWriterProfile),
      replies_(participant, dds::kCorrectionReplyTopic, dds::kCommandWriterProfile),
      catch_up_corrections_(participant, dds::kCatchUpCorrectionsTopic, dds::kCommandWriterProfile),
      status_(participant, dds::kStoreStatusTopic, dds::kStoreStatusWriterProfile),
      submissions_(participant, dds::kCorrectionSubmitTopic, dds::kCommandReaderProfile,
                   [this](const msg::CorrectionSubmit& s, const auto& info) {
                     on_submit(s, info, SubmitChannel::kSubmissions);
                   }),
      teacher_commands_(participant, dds::kTeacherCommandTopic, dds::kCommandReaderProfile,
                        [this](const msg::CorrectionSubmit& s, const auto& info) {
                          on_submit(s, info, SubmitChannel::kTeacherCommands);
                        }),
      catch_ups_(participant, dds::kCatchUpTopic, dds::kCommandReaderProfile,
                 [this](const msg::CatchUpRequest& c, const auto& info) {
                   enqueue(writer_of(info), RequestKind::kCatchUp,
                           Addressee{c.client_id(), c.request_id(), c.incarnation()}, [&] {
                             return Item{CatchUp{c.client_id(), c.request_id(), c.incarnation(),
                                                 c.from_revision()}};
                           });
                 }) {
  thread_ = std::thread([this] { run(); });
}

StoreService::~StoreService() { stop(); }

void StoreService::on_submit(const msg::CorrectionSubmit& s,
                             const eprosima::fastdds::dds::SampleInfo& info,
                             SubmitChannel channel) {
  enqueue(
      writer_of(info), RequestKind::kSubmission,
      Addressee{s.client_id(), s.request_id(), s.incarnation()}, [&] {
        auto refused = refusal(s.op(), channel);
        // A warning (at most one a second) for the operator: a robot tried.
        if (refused) {
          dds::detail::report_refused(dds::kCorrectionSubmitTopic,
                                      info.sample_identity.writer_guid(), refused->message);
        }
        auto request = refused ? Result<store::ChangeRequest>(*refused)
                               : from_msg(s, store_.decision_config());
        // keeps_approvals() and engine_name() are constant: safe on this thread.
        if (request) {
          if (auto accepted = store::engine_accepts(store_, request.value()); !accepted) {
            request = accepted.error();
          }
        }
        return Item{Submission{s.client_id(), s.request_id(), s.incarnation(), std::move(request)}};
      });
}

void StoreService::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

ServiceCounters StoreService::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

void StoreService::refuse(const Addressee& to, Admission why) {
  msg::CorrectionReply reply;
  reply.client_id(to.client_id);
  reply.request_id(to.request_id);
  reply.incarnation(to.incarnation);
  reply.status(msg::REPLY_RETRY_LATER);
  // On a DDS thread: the store is the commit thread's, so its last copied revision.
  reply.revision(known_revision_.load(std::memory_order_relaxed));
  reply.reason(std::string("retry later: ") + describe(why));
  if (!replies_.write(reply)) spdlog::debug("refusal not written");
}

msg::Correction StoreService::versioned_msg(const core::Correction& correction) const {
  auto sample = dds::to_msg(correction);
  // A cache holding this version can then tell which database it came from.
  sample.store_uuid(store_.store_uuid());
  return sample;
}

void StoreService::publish(const core::Correction& correction) {
  if (!corrections_.write(versioned_msg(correction))) {
    spdlog::error("correction {} (revision {}) could not be published", correction.id,
                  correction.revision);
  }
}

void StoreService::publish_status(msg::StoreHealth health) {
  msg::StoreStatus status;
  if (health == msg::STORE_UNHEALTHY) status.reason(unhealthy_reason_.substr(0, 128));
  status.store_id(store_.store_id());
  status.store_uuid(store_.store_uuid());
  status.revision(store_.revision());
  status.live_count(static_cast<std::uint32_t>(store_.live_count()));
  status.health(health);
  status.engine(store_.engine_name().substr(0, 8));
  status.location(store_.location().substr(0, 128));
  status.quorum(store_.quorum_answers());
  status.gateway(gateway_name_);
  status.uptime_ms(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                                  std::chrono::steady_clock::now() - started_)
                                                  .count()));
  if (!status_.write(status)) spdlog::warn("store status not published");
}

// The corrections topic keeps no history for late joiners (docs/topics.md): a client
// asks for what it lacks with a catch-up when it sees this store's status, so nothing
// is republished here, and start-up costs the same at any size.
void StoreService::announce_start() {
  spdlog::info("serving {} live corrections at revision {}", store_.live_count(),
               store_.revision());
  // Storage is probed before the first status, not found failing by the first
  // submission (issue 26: HEALTHY on a full disk, a read-only file, below the reserve).
  if (auto probe = store_.probe_writable(); !probe) set_unhealthy(probe.error().message);
  publish_status(unhealthy_ ? msg::STORE_UNHEALTHY : msg::STORE_HEALTHY);
}

// Hysteresis: unhealthy from the first storage error until a commit or a probe
// succeeds, logged once each way, so the status does not flap while storage fails.
void StoreService::set_unhealthy(const std::string& reason) {
  if (!unhealthy_) spdlog::error("store UNHEALTHY: {}", reason);
  unhealthy_ = true;
  unhealthy_reason_ = reason;
}

void StoreService::set_healthy(const char* how) {
  if (unhealthy_) spdlog::info("store HEALTHY again ({})", how);
  unhealthy_ = false;
  unhealthy_reason_.clear();
}

void StoreService::count(const store::ChangeOutcome& out, const store::ChangeRequest& request,
                         ServiceCounters& delta) {
  switch (out.status) {
    case store::ChangeOutcome::Status::kCommitted:
      ++delta.committed;
      if (!out.conflicts.empty()) {
        spdlog::info("correction {} conflicts with {} live corrections", out.correction_id,
                     out.conflicts.size());
      }
      break;
    case store::ChangeOutcome::Status::kDuplicate:
      ++delta.duplicates;
      break;
    case store::ChangeOutcome::Status::kRejected:
      ++delta.rejected;
      spdlog::debug("submission {}/{} rejected: {}", request.client_id, request.request_id,
                    out.reason);
      break;
    case store::ChangeOutcome::Status::kRetryLater:
      ++delta.storage_errors;
      break;
  }
}

void StoreService::commit_and_reply(const std::vector<store::ChangeRequest>& requests,
                                    ServiceCounters& delta) {
  const auto commit_start = std::chrono::steady_clock::now();
  const auto outcomes = store_.commit(requests);
  const auto commit_end = std::chrono::steady_clock::now();
  delta.commit_ns_total += elapsed_ns(commit_start, commit_end);
  delta.largest_batch = requests.size();
  ++delta.batches;
  bool committed = false;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& out = outcomes[i];
    count(out, requests[i], delta);
    if (out.status == store::ChangeOutcome::Status::kRetryLater) {
      set_unhealthy(out.reason);
    } else {
      committed = true;
    }
    // A retry-later reply too: the client then sends the same request id again.
    if (!replies_.write(to_reply(requests[i].client_id, requests[i].request_id,
                                 requests[i].incarnation, out))) {
      spdlog::warn("reply to {}/{} not written", requests[i].client_id, requests[i].request_id);
    }
  }
  // Replies first: the submitters wait on them, the robots' copies are not awaited.
  for (const auto& out : outcomes) {
    for (const auto& v : out.versions) publish(v);
  }
  delta.reply_ns_total += elapsed_ns(commit_end, std::chrono::steady_clock::now());
  if (committed) set_healthy("a commit succeeded");
  if (delta.storage_errors > 0) {
    spdlog::debug("{} submissions answered retry later: {}", delta.storage_errors,
                  outcomes.empty() ? "" : outcomes.back().reason);
  }
}

void StoreService::answer_catch_up(const CatchUp& c, ServiceCounters& delta) {
  // Only to the client that asked: the others already have these versions.
  // One more than a page tells whether there is more, without reading the rest.
  std::vector<core::Correction> changes;
  try {
    changes = store_.newest_after(c.from_revision, options_.catch_up_page + 1);
  } catch (const std::exception& e) {
    // A storage error reading: answered "retry later" like a failed commit (the read
    // holds no transaction past the statement), and the client asks again after its
    // catch_up_retry. It used to escape the commit thread: std::terminate (issue 26).
    set_unhealthy(std::string("catch-up read failed: ") + e.what());
    ++delta.storage_errors;
    store::ChangeOutcome later;
    later.status = store::ChangeOutcome::Status::kRetryLater;
    later.revision = store_.revision();
    later.reason = std::string("catch-up not answered: ") + e.what();
    if (!replies_.write(to_reply(c.client_id, c.request_id, c.incarnation, later))) {
      spdlog::warn("catch-up refusal not written");
    }
    return;
  }
  const bool more = changes.size() > options_.catch_up_page;
  if (more) changes.resize(options_.catch_up_page);  // newest_after is in revision order
  for (const auto& v : changes) {
    msg::CatchUpCorrection sample;
    sample.client_id(c.client_id);
    sample.revision(v.revision);
    sample.request_id(c.request_id);
    sample.incarnation(c.incarnation);
    sample.version(versioned_msg(v));
    if (!catch_up_corrections_.write(sample)) {
      spdlog::error("correction {} (revision {}) not sent to client {} for its catch-up", v.id,
                    v.revision, c.client_id);
    }
  }
  store::ChangeOutcome done;
  done.status = store::ChangeOutcome::Status::kCommitted;
  done.revision = more ? changes.back().revision : store_.revision();
  done.reason = "catch-up: " + std::to_string(changes.size()) + " corrections" +
                (more ? ", more after revision " + std::to_string(done.revision) : "");
  auto reply = to_reply(c.client_id, c.request_id, c.incarnation, done);
  reply.more(more);
  if (!replies_.write(reply)) {
    spdlog::warn("catch-up reply not written");
  }
  ++delta.catch_ups;
  spdlog::debug("catch-up for client {} from revision {}: {} corrections", c.client_id,
                c.from_revision, changes.size());
}

ServiceCounters StoreService::serve(const std::vector<Item>& items) {
  std::vector<store::ChangeRequest> requests;
  std::vector<msg::CorrectionReply> early_replies;
  std::vector<const CatchUp*> catch_ups;
  for (const auto& item : items) {
    if (const auto* s = std::get_if<Submission>(&item)) {
      if (s->request) {
        requests.push_back(s->request.value());
      } else {
        store::ChangeOutcome bad;
        bad.reason = s->request.error().message;
        early_replies.push_back(to_reply(s->client_id, s->request_id, s->incarnation, bad));
        spdlog::debug("submission {}/{} rejected: {}", s->client_id, s->request_id, bad.reason);
      }
    } else {
      catch_ups.push_back(&std::get<CatchUp>(item));
    }
  }
  ServiceCounters delta;
  delta.submissions = requests.size() + early_replies.size();
  delta.rejected = early_replies.size();
  if (!requests.empty()) commit_and_reply(requests, delta);
  for (const auto& reply : early_replies) {
    if (!replies_.write(reply)) spdlog::warn("reply not written");
  }
  for (const auto* c : catch_ups) answer_catch_up(*c, delta);
  return delta;
}

void StoreService::report_status(const ServiceCounters& /*delta*/, StatusClock& clock) {
  const auto now = std::chrono::steady_clock::now();
  const bool period_over = now - clock.last >= options_.status_period;
  // While unhealthy, find out whether storage works again; while healthy, whether it
  // still does (a disk filled by another program, a file made read-only), every
  // kHealthyProbePeriods status periods.
  constexpr int kHealthyProbePeriods = 10;
  const bool probe_due = unhealthy_
                             ? period_over
                             : now - clock.probed >= kHealthyProbePeriods * options_.status_period;
  if (probe_due) {
    clock.probed = now;
    if (auto probe = store_.probe_writable(); probe) {
      set_healthy("a probe write succeeded");
    } else {
      set_unhealthy(probe.error().message);
    }
  }
  if (period_over ||
      (store_.revision() != clock.revision && now - clock.last >= options_.status_period / 5) ||
      unhealthy_ != reported_unhealthy_) {
    reported_unhealthy_ = unhealthy_;
    publish_status(unhealthy_ ? msg::STORE_UNHEALTHY : msg::STORE_HEALTHY);
    if (store_.revision() != clock.revision) {
      spdlog::info("revision {} ({} live)", store_.revision(), store_.live_count());
    }
    clock.revision = store_.revision();
    clock.last = now;
  }
}

void StoreService::add_locked(const ServiceCounters& delta) {
  counters_.submissions += delta.submissions;
  counters_.committed += delta.committed;
  counters_.duplicates += delta.duplicates;
  counters_.rejected += delta.rejected;
  counters_.batches += delta.batches;
  counters_.catch_ups += delta.catch_ups;
  counters_.storage_errors += delta.storage_errors;
  counters_.largest_batch = std::max(counters_.largest_batch, delta.largest_batch);
  counters_.commit_ns_total += delta.commit_ns_total;
  counters_.reply_ns_total += delta.reply_ns_total;
  counters_.revision = store_.revision();
  counters_.live = store_.live_count();
  known_revision_.store(counters_.revision, std::memory_order_relaxed);
}

// Other gateways in front of the same etcd cluster commit too: follow their changes
// and publish them, so that this gateway's robots see one contiguous stream (SQLite:
// the only writer, refresh() is false at once).
void StoreService::follow_others() {
  const auto before = store_.revision();
  auto moved = store_.refresh();
  if (!moved) {
    set_unhealthy("following the other gateways: " + moved.error().message);
    return;
  }
  if (!moved.value()) return;
  const auto changes = store_.newest_after(before);
  for (const auto& c : changes) publish(c);
  spdlog::debug("followed revisions {}..{} of other gateways", before + 1, store_.revision());
}

// Whether the engine tells of other writers' commits: then they are followed as they
// come, and polled only as a safety net.
bool StoreService::start_watching() {
  if (!options_.follow_by_watch) return false;
  const bool watching = store_.watch_others([this] {
    {
      std::lock_guard lock(mutex_);
      others_committed_ = true;
    }
    wake_.notify_one();
  });
  if (watching) spdlog::info("following other gateways by a watch of the store's head");
  return watching;
}

void StoreService::run() {
  {
    std::lock_guard lock(mutex_);
    add_locked(ServiceCounters{});
  }
  announce_start();
  StatusClock clock{std::chrono::steady_clock::now(), store_.revision(),
                    std::chrono::steady_clock::now()};
  auto last_refusal_log = std::chrono::steady_clock::now() - 1s;
  auto last_follow = std::chrono::steady_clock::now();
  const auto follow_period =
      start_watching() ? options_.follow_poll_period : options_.status_period / 5;
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait_for(lock, options_.status_period / 5,
                   [&] { return stopping_ || !queue_.empty() || others_committed_; });
    if (stopping_) break;
    const bool others_committed = std::exchange(others_committed_, false);
    // Round robin over the writers: a flooding writer delays the others by at most
    // one item each per round (admission.hpp).
    std::vector<Item> items = queue_.pop_batch(options_.max_batch);
    const auto now = std::chrono::steady_clock::now();
    // One line a second at most, however hard a flood comes.
    const bool log_refusals = refused_since_report_ > 0 && now - last_refusal_log >= 1s;
    const auto refused = log_refusals ? std::exchange(refused_since_report_, 0) : 0;
    const auto writers = queue_.writers();
    lock.unlock();
    if (log_refusals) {
      last_refusal_log = now;
      spdlog::warn("refused {} requests over their writers' limits ({} writers tracked)", refused,
                   writers);
    }
    const auto delta = serve(items);
    if (others_committed || now - last_follow >= follow_period) {
      follow_others();
      last_follow = now;
    }
    report_status(delta, clock);
    lock.lock();
    add_locked(delta);
  }
  lock.unlock();
  store_.watch_others({});  // the watch calls into this service: stopped first
  publish_status(msg::STORE_STOPPING);
}

}  // namespace cdemo::store_service
