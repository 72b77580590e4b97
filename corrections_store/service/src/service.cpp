#include "cdemo/store_service/service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <utility>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"

namespace cdemo::store_service {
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
  return msg::REPLY_REJECTED;
}

Result<store::ChangeRequest> from_msg(const msg::CorrectionSubmit& s,
                                      const core::DecisionConfig& config) {
  store::ChangeRequest r;
  r.client_id = s.client_id();
  r.request_id = s.request_id();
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

msg::CorrectionReply to_reply(std::uint32_t client_id, std::uint64_t request_id,
                              const store::ChangeOutcome& outcome) {
  msg::CorrectionReply reply;
  reply.client_id(client_id);
  reply.request_id(request_id);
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
}

StoreService::StoreService(dds::Participant& participant, store::CorrectionStore& store,
                           ServiceOptions options)
    : store_(store),
      options_(options),
      started_(std::chrono::steady_clock::now()),
      corrections_(participant, dds::kCorrectionsTopic, dds::kCorrectionsWriterProfile),
      replies_(participant, dds::kCorrectionReplyTopic, dds::kCommandWriterProfile),
      catch_up_corrections_(participant, dds::kCatchUpCorrectionsTopic, dds::kCommandWriterProfile),
      status_(participant, dds::kStoreStatusTopic, dds::kStatusWriterProfile),
      submissions_(participant, dds::kCorrectionSubmitTopic, dds::kCommandReaderProfile,
                   [this](const msg::CorrectionSubmit& s, const auto& /*info*/) {
                     enqueue(Submission{s.client_id(), s.request_id(),
                                        from_msg(s, store_.decision_config())});
                   }),
      catch_ups_(participant, dds::kCatchUpTopic, dds::kCommandReaderProfile,
                 [this](const msg::CatchUpRequest& c, const auto& /*info*/) {
                   enqueue(CatchUp{c.client_id(), c.request_id(), c.from_revision()});
                 }) {
  options_.validate();
  thread_ = std::thread([this] { run(); });
}

StoreService::~StoreService() { stop(); }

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

void StoreService::enqueue(Item item) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(item));
  }
  wake_.notify_one();
}

void StoreService::publish(const core::Correction& correction) {
  if (!corrections_.write(dds::to_msg(correction))) {
    spdlog::error("correction {} (revision {}) could not be published", correction.id,
                  correction.revision);
  }
}

void StoreService::publish_status(msg::StoreHealth health) {
  msg::StoreStatus status;
  status.store_id(store_.store_id());
  status.revision(store_.revision());
  status.live_count(static_cast<std::uint32_t>(store_.live_count()));
  status.health(health);
  status.uptime_ms(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                                  std::chrono::steady_clock::now() - started_)
                                                  .count()));
  if (!status_.write(status)) spdlog::warn("store status not published");
}

void StoreService::publish_everything() {
  const auto everything = store_.newest_after(0);
  for (const auto& c : everything) publish(c);
  spdlog::info("published {} corrections at revision {} ({} live)", everything.size(),
               store_.revision(), store_.live_count());
  publish_status(msg::STORE_HEALTHY);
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
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& out = outcomes[i];
    count(out, requests[i], delta);
    // No reply for a storage error: the client retries with the same request id.
    if (out.status == store::ChangeOutcome::Status::kRetryLater) continue;
    if (!replies_.write_once(to_reply(requests[i].client_id, requests[i].request_id, out))) {
      spdlog::warn("reply to {}/{} not written", requests[i].client_id, requests[i].request_id);
    }
  }
  // Replies first: the submitters wait on them, the robots' copies are not awaited.
  for (const auto& out : outcomes) {
    for (const auto& v : out.versions) publish(v);
  }
  delta.reply_ns_total += elapsed_ns(commit_end, std::chrono::steady_clock::now());
  if (delta.storage_errors > 0) {
    spdlog::error("{} submissions not committed: {}", delta.storage_errors,
                  outcomes.empty() ? "" : outcomes.back().reason);
  }
}

void StoreService::answer_catch_up(const CatchUp& c, ServiceCounters& delta) {
  // Only to the client that asked: the others already have these versions.
  const auto changes = store_.newest_after(c.from_revision);
  for (const auto& v : changes) {
    msg::CatchUpCorrection sample;
    sample.client_id(c.client_id);
    sample.revision(v.revision);
    sample.request_id(c.request_id);
    sample.version(dds::to_msg(v));
    if (!catch_up_corrections_.write_once(sample)) {
      spdlog::error("correction {} (revision {}) not sent to client {} for its catch-up", v.id,
                    v.revision, c.client_id);
    }
  }
  store::ChangeOutcome done;
  done.status = store::ChangeOutcome::Status::kCommitted;
  done.revision = store_.revision();
  done.reason = "catch-up: " + std::to_string(changes.size()) + " corrections";
  if (!replies_.write_once(to_reply(c.client_id, c.request_id, done))) {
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
        early_replies.push_back(to_reply(s->client_id, s->request_id, bad));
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
    if (!replies_.write_once(reply)) spdlog::warn("reply not written");
  }
  for (const auto* c : catch_ups) answer_catch_up(*c, delta);
  return delta;
}

void StoreService::report_status(const ServiceCounters& delta, StatusClock& clock) {
  const auto now = std::chrono::steady_clock::now();
  const bool degraded = delta.storage_errors > 0;
  if (now - clock.last >= options_.status_period ||
      (store_.revision() != clock.revision && now - clock.last >= options_.status_period / 5) ||
      degraded != degraded_) {
    degraded_ = degraded;
    publish_status(degraded_ ? msg::STORE_DEGRADED : msg::STORE_HEALTHY);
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
}

void StoreService::run() {
  publish_everything();
  StatusClock clock{std::chrono::steady_clock::now(), store_.revision()};
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait_for(lock, options_.status_period / 5, [&] { return stopping_ || !queue_.empty(); });
    if (stopping_) break;
    std::vector<Item> items;
    while (!queue_.empty() && items.size() < options_.max_batch) {
      items.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    lock.unlock();
    const auto delta = serve(items);
    report_status(delta, clock);
    lock.lock();
    add_locked(delta);
  }
  lock.unlock();
  publish_status(msg::STORE_STOPPING);
}

}  // namespace cdemo::store_service
