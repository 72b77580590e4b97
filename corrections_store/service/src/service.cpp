#include "cdemo/store_service/service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>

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

Result<store::ChangeRequest> from_msg(const msg::CorrectionSubmit& s) {
  store::ChangeRequest r;
  r.client_id = s.client_id();
  r.request_id = s.request_id();
  switch (s.op()) {
    case msg::OP_ADD:
      r.op = store::ChangeOp::kAdd;
      break;
    case msg::OP_SUPERSEDE:
      r.op = store::ChangeOp::kSupersede;
      break;
    case msg::OP_RETRACT:
      r.op = store::ChangeOp::kRetract;
      break;
    case msg::OP_REVERT:
      r.op = store::ChangeOp::kRevert;
      break;
    default:
      return Error{"op: unknown operation " + std::to_string(static_cast<int>(s.op()))};
  }
  r.target_id = s.target_id();
  r.target_revision = s.target_revision();
  if (r.op == store::ChangeOp::kAdd) {
    auto point = dds::from_msg(s.point());
    if (!point) return Error{"point: " + point.error().message};
    r.point = point.value();
    const auto& st = s.state();
    r.state.robot_id = st.robot_id();
    r.state.time_ns = static_cast<std::int64_t>(st.time_ns());
    r.state.slot_dist = st.slot_dist();
    r.state.goal_flags.assign(st.goal_flags().begin(), st.goal_flags().end());
    r.state.goal_angle = st.goal_angle();
    r.state.goal_dist = st.goal_dist();
  }
  if (r.op == store::ChangeOp::kAdd || r.op == store::ChangeOp::kSupersede) {
    if (s.choice().action() == msg::ACTION_SHOOT) {
      r.choice.action = core::Action::kShoot;
    } else if (s.choice().action() == msg::ACTION_DRIBBLE) {
      r.choice.action = core::Action::kDribble;
    } else {
      return Error{"choice.action: unknown action " +
                   std::to_string(static_cast<int>(s.choice().action()))};
    }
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
  switch (outcome.status) {
    case store::ChangeOutcome::Status::kCommitted:
      reply.status(msg::REPLY_COMMITTED);
      break;
    case store::ChangeOutcome::Status::kDuplicate:
      reply.status(msg::REPLY_DUPLICATE);
      break;
    default:
      reply.status(msg::REPLY_REJECTED);
      break;
  }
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
                     enqueue(Submission{s.client_id(), s.request_id(), from_msg(s)});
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

void StoreService::run() {
  const auto everything = store_.newest_after(0);
  for (const auto& c : everything) publish(c);
  spdlog::info("published {} corrections at revision {} ({} live)", everything.size(),
               store_.revision(), store_.live_count());
  publish_status(msg::STORE_HEALTHY);
  auto last_status = std::chrono::steady_clock::now();
  std::uint64_t status_revision = store_.revision();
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
    std::vector<store::ChangeRequest> requests;
    std::vector<const Submission*> sources;
    std::vector<msg::CorrectionReply> early_replies;
    std::vector<const CatchUp*> catch_ups;
    for (const auto& item : items) {
      if (const auto* s = std::get_if<Submission>(&item)) {
        if (s->request) {
          requests.push_back(s->request.value());
          sources.push_back(s);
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
    if (!requests.empty()) {
      const auto commit_start = std::chrono::steady_clock::now();
      const auto outcomes = store_.commit(requests);
      const auto commit_end = std::chrono::steady_clock::now();
      delta.commit_ns_total += elapsed_ns(commit_start, commit_end);
      delta.largest_batch = requests.size();
      ++delta.batches;
      for (std::size_t i = 0; i < outcomes.size(); ++i) {
        const auto& out = outcomes[i];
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
            spdlog::debug("submission {}/{} rejected: {}", requests[i].client_id,
                          requests[i].request_id, out.reason);
            break;
          case store::ChangeOutcome::Status::kRetryLater:
            ++delta.storage_errors;
            break;
        }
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
    for (const auto& reply : early_replies) {
      if (!replies_.write_once(reply)) spdlog::warn("reply not written");
    }
    for (const auto* c : catch_ups) {
      // Only to the client that asked: the others already have these versions.
      const auto changes = store_.newest_after(c->from_revision);
      for (const auto& v : changes) {
        msg::CatchUpCorrection sample;
        sample.client_id(c->client_id);
        sample.revision(v.revision);
        sample.request_id(c->request_id);
        sample.version(dds::to_msg(v));
        if (!catch_up_corrections_.write_once(sample)) {
          spdlog::error("correction {} (revision {}) not sent to client {} for its catch-up", v.id,
                        v.revision, c->client_id);
        }
      }
      store::ChangeOutcome done;
      done.status = store::ChangeOutcome::Status::kCommitted;
      done.revision = store_.revision();
      done.reason = "catch-up: " + std::to_string(changes.size()) + " corrections";
      if (!replies_.write_once(to_reply(c->client_id, c->request_id, done))) {
        spdlog::warn("catch-up reply not written");
      }
      ++delta.catch_ups;
      spdlog::debug("catch-up for client {} from revision {}: {} corrections", c->client_id,
                    c->from_revision, changes.size());
    }
    const auto now = std::chrono::steady_clock::now();
    const bool degraded = delta.storage_errors > 0;
    if (now - last_status >= options_.status_period ||
        (store_.revision() != status_revision && now - last_status >= options_.status_period / 5) ||
        degraded != degraded_) {
      degraded_ = degraded;
      publish_status(degraded_ ? msg::STORE_DEGRADED : msg::STORE_HEALTHY);
      if (store_.revision() != status_revision) {
        spdlog::info("revision {} ({} live)", store_.revision(), store_.live_count());
      }
      status_revision = store_.revision();
      last_status = now;
    }
    lock.lock();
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
  lock.unlock();
  publish_status(msg::STORE_STOPPING);
}

}  // namespace cdemo::store_service
