#include "cdemo/store_client/store_client.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/identity.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/formats/json_formats.hpp"

namespace cdemo::store_client {

namespace {

using Clock = std::chrono::steady_clock;

class SystemWallClock final : public WallClock {
 public:
  [[nodiscard]] std::int64_t now_ns() const override {
    return static_cast<std::int64_t>(dds::wall_clock_ns());
  }
};

SubmitOutcome outcome_from(const msg::CorrectionReply& reply) {
  SubmitOutcome out;
  switch (reply.status()) {
    case msg::REPLY_COMMITTED:
      out.status = SubmitOutcome::Status::kCommitted;
      break;
    case msg::REPLY_DUPLICATE:
      out.status = SubmitOutcome::Status::kDuplicate;
      break;
    case msg::REPLY_RETRY_LATER:
      out.status = SubmitOutcome::Status::kRetryLater;
      break;
    default:
      out.status = SubmitOutcome::Status::kRejected;
      break;
  }
  out.revision = reply.revision();
  out.correction_id = reply.correction_id();
  out.reason = reply.reason();
  out.conflicts = reply.conflicts();
  return out;
}

std::string checked_teacher(const std::string& teacher) {
  if (teacher.size() > dds::kMaxTeacherIdLength) {
    throw std::invalid_argument("teacher id longer than " +
                                std::to_string(dds::kMaxTeacherIdLength) + " characters");
  }
  return teacher;
}

}  // namespace

std::string_view to_string(SubmitOutcome::Status status) {
  switch (status) {
    case SubmitOutcome::Status::kCommitted:
      return "committed";
    case SubmitOutcome::Status::kDuplicate:
      return "duplicate";
    case SubmitOutcome::Status::kRejected:
      return "rejected";
    case SubmitOutcome::Status::kTimeout:
      return "timeout";
    case SubmitOutcome::Status::kRetryLater:
      return "retry later";
  }
  return "unknown";
}

void ClientOptions::validate() const {
  if (retry_interval.count() <= 0) throw std::invalid_argument("retry_interval must be positive");
  if (max_retry_interval < retry_interval) {
    throw std::invalid_argument("max_retry_interval must be at least retry_interval");
  }
}

void LiveSetOptions::validate() const {
  if (cache_write_interval.count() <= 0) {
    throw std::invalid_argument("cache_write_interval must be positive");
  }
  if (catch_up_retry.count() <= 0) throw std::invalid_argument("catch_up_retry must be positive");
  if (gap_grace.count() <= 0) throw std::invalid_argument("gap_grace must be positive");
}

// ---------------------------------------------------------------- StoreClient

StoreClient::StoreClient(dds::Participant& participant, std::uint32_t client_id,
                         const core::DecisionConfig& config, ClientOptions options)
    : client_id_(client_id),
      incarnation_(options.incarnation != 0 ? options.incarnation : dds::random_incarnation()),
      config_(config),
      options_(std::move(options)),
      next_request_id_(options_.first_request_id != 0 ? options_.first_request_id : 1),
      participant_(participant),
      writer_(participant, dds::kCorrectionSubmitTopic, dds::kCommandWriterProfile),
      // Only this client's replies; the writer filters, so others' never arrive.
      reader_(
          participant, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
          [this](const msg::CorrectionReply& reply, const auto& /*info*/) { on_reply(reply); }, {},
          client_id) {
  if (client_id == 0) throw std::invalid_argument("client_id must not be 0");
  config_.validate();
  options_.validate();
  if (!options_.clock) options_.clock = std::make_shared<SystemWallClock>();
  if (options_.teacher_commands) (void)writer_for(msg::OP_RETRACT);
  if (!options_.outbox_path.empty()) resubmit_outbox();
  async_thread_ = std::thread([this] { async_loop(); });
}

// What an earlier run left unanswered goes out again under its ORIGINAL
// (incarnation, request_id): the store answers DUPLICATE for what it has.
void StoreClient::resubmit_outbox() {
  auto opened = Outbox::open(options_.outbox_path, config_);
  if (!opened) throw std::runtime_error(opened.error().message);
  outbox_.emplace(std::move(opened).value());
  const auto pending = outbox_->pending();
  spdlog::info("outbox {}: {} corrections pending from earlier runs{}", outbox_->path(),
               pending.size(), pending.empty() ? "" : "; resubmitting them");
  const auto now = Clock::now();
  for (const auto& e : pending) {
    auto sample = make_add(e.point, e.state, e.choice, e.author_robot, e.teacher, e.kind);
    sample.client_id(client_id_);
    sample.incarnation(e.incarnation);
    sample.request_id(e.request_id);
    async_.emplace(RequestKey{e.incarnation, e.request_id},
                   AsyncEntry{std::move(sample), now, options_.retry_interval});
  }
}

StoreClient::~StoreClient() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (auto& [id, waiter] : waiting_) waiter->answered.notify_all();
  }
  changed_.notify_all();
  async_thread_.join();
  if (outbox_) journal_done(std::exchange(to_journal_, {}));  // answered while stopping
  if (!async_.empty() && outbox_) {
    spdlog::warn("store client {}: {} corrections not yet acknowledged by the store; kept in {}",
                 client_id_, async_.size(), outbox_->path());
  } else if (!async_.empty()) {
    spdlog::warn("store client {}: {} asynchronous submissions were never answered", client_id_,
                 async_.size());
  }
}

std::uint64_t StoreClient::next_request_id() { return next_request_id_.fetch_add(1); }

dds::Writer<msg::CorrectionSubmitPubSubType>& StoreClient::writer_for(msg::ChangeOp op) {
  // Additions only on correction_submit (what a robot may publish); supersede, retract
  // and revert are teacher commands.
  if (op == msg::OP_ADD) return writer_;
  std::lock_guard lock(teacher_writer_mutex_);
  if (!teacher_writer_) {
    teacher_writer_ = std::make_unique<dds::Writer<msg::CorrectionSubmitPubSubType>>(
        participant_, dds::kTeacherCommandTopic, dds::kCommandWriterProfile);
  }
  return *teacher_writer_;
}

bool StoreClient::wait_for_store(std::chrono::milliseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  const auto teacher_matched = [this] {
    std::lock_guard lock(teacher_writer_mutex_);
    return !teacher_writer_ || teacher_writer_->matched() > 0;
  };
  while (writer_.matched() == 0 || reader_.matched() == 0 || !teacher_matched()) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Matched on (incarnation, request_id): a reply for another process that drew the
// same client id, or for an earlier life of this one, matches nothing here.
void StoreClient::on_reply(const msg::CorrectionReply& reply) {
  if (reply.client_id() != client_id_) return;
  {
    std::lock_guard lock(mutex_);
    const RequestKey key{reply.incarnation(), reply.request_id()};
    if (auto it = waiting_.find(key); it != waiting_.end()) {
      // RETRY_LATER is no final answer: submit() keeps it as the reason to give if
      // its retries run out, and sends the request again.
      if (!it->second->outcome) {
        it->second->outcome = outcome_from(reply);
        it->second->answered.notify_one();
      }
      return;
    }
  }
  on_async_reply(reply);
}

// An entry leaves the queue (and the outbox) only once the store has answered it
// for good; RETRY_LATER keeps it for the next retry.
void StoreClient::on_async_reply(const msg::CorrectionReply& reply) {
  const RequestKey key{reply.incarnation(), reply.request_id()};
  const auto outcome = outcome_from(reply);
  {
    std::lock_guard lock(mutex_);
    if (async_.count(key) == 0) return;
    if (outcome.status == SubmitOutcome::Status::kRetryLater) {
      spdlog::info("store client {}: submission {} to be retried: {}", client_id_,
                   reply.request_id(), outcome.reason);
      return;
    }
    if (!outcome.accepted()) {
      spdlog::error("store client {}: asynchronous submission {} rejected: {}", client_id_,
                    reply.request_id(), outcome.reason);
    }
    if (outbox_) to_journal_.emplace_back(key, std::string(to_string(outcome.status)));
    async_.erase(key);
  }
  changed_.notify_all();
}

void StoreClient::journal_done(const std::vector<std::pair<RequestKey, std::string>>& answered) {
  for (const auto& [key, status] : answered) {
    if (auto done = outbox_->done(key.first, key.second, status); !done) {
      // Kept in the journal: the next run resubmits it and gets DUPLICATE.
      spdlog::error("{}", done.error().message);
    }
  }
}

SubmitOutcome StoreClient::submit(msg::CorrectionSubmit sample, std::chrono::milliseconds timeout) {
  sample.client_id(client_id_);
  if (sample.request_id() == 0) sample.request_id(next_request_id());
  if (sample.incarnation() == 0) sample.incarnation(incarnation_);
  const std::uint64_t request_id = sample.request_id();
  const RequestKey key{sample.incarnation(), request_id};
  auto& writer = writer_for(sample.op());
  auto waiter = std::make_shared<Waiter>();
  std::unique_lock lock(mutex_);
  waiting_[key] = waiter;
  const auto deadline = Clock::now() + timeout;
  auto interval = options_.retry_interval;
  std::optional<SubmitOutcome> retry_later;  // the last retry-later answer, if any
  while (!waiter->outcome) {
    lock.unlock();
    // A write fails only when the history is full; the retry below covers that too.
    if (!writer.write(sample)) spdlog::debug("submission {} not written; will retry", request_id);
    lock.lock();
    const auto next = std::min(deadline, Clock::now() + interval);
    waiter->answered.wait_until(lock, next,
                                [&] { return waiter->outcome.has_value() || stopping_; });
    if (waiter->outcome && waiter->outcome->status == SubmitOutcome::Status::kRetryLater) {
      // Not stored: send the same request again after the interval, until the deadline.
      retry_later = std::move(waiter->outcome);
      waiter->outcome.reset();
      waiter->answered.wait_until(lock, std::min(deadline, Clock::now() + interval),
                                  [&] { return stopping_; });
    }
    if (waiter->outcome || stopping_ || Clock::now() >= deadline) break;
    interval = std::min(interval * 2, options_.max_retry_interval);
  }
  waiting_.erase(key);
  if (waiter->outcome) return *waiter->outcome;
  if (retry_later) return *retry_later;
  SubmitOutcome timed_out;
  timed_out.reason = "no reply from the store within " + std::to_string(timeout.count()) + " ms";
  return timed_out;
}

msg::CorrectionSubmit StoreClient::make_add(core::DecisionPoint point,
                                            const core::ObservedState& state, core::Choice choice,
                                            std::uint32_t author_robot, const std::string& teacher,
                                            core::CorrectionKind kind) {
  msg::CorrectionSubmit sample;
  sample.op(msg::OP_ADD);
  sample.kind(dds::to_msg(kind));
  sample.point(dds::to_msg(point));
  sample.state(dds::to_msg(state));
  sample.choice(dds::to_msg(choice));
  sample.author_robot(author_robot);
  sample.teacher_id(checked_teacher(teacher));
  return sample;
}

SubmitOutcome StoreClient::add(core::DecisionPoint point, const core::ObservedState& state,
                               core::Choice choice, std::uint32_t author_robot,
                               const std::string& teacher, std::chrono::milliseconds timeout,
                               core::CorrectionKind kind) {
  return submit(make_add(point, state, choice, author_robot, teacher, kind), timeout);
}

msg::CorrectionSubmit StoreClient::make_change(msg::ChangeOp op, std::uint64_t target_id,
                                               std::uint64_t target_revision,
                                               std::optional<core::Choice> choice,
                                               const std::string& teacher) {
  msg::CorrectionSubmit sample;
  sample.op(op);
  sample.target_id(target_id);
  sample.target_revision(target_revision);
  if (choice) sample.choice(dds::to_msg(*choice));
  sample.teacher_id(checked_teacher(teacher));
  return sample;
}

SubmitOutcome StoreClient::supersede(std::uint64_t id, core::Choice choice,
                                     const std::string& teacher, std::chrono::milliseconds timeout,
                                     std::uint64_t target_revision) {
  return submit(make_change(msg::OP_SUPERSEDE, id, target_revision, choice, teacher), timeout);
}

SubmitOutcome StoreClient::retract(std::uint64_t id, const std::string& teacher,
                                   std::chrono::milliseconds timeout) {
  return submit(make_change(msg::OP_RETRACT, id, 0, std::nullopt, teacher), timeout);
}

SubmitOutcome StoreClient::revert(std::uint64_t to_revision, const std::string& teacher,
                                  std::chrono::milliseconds timeout) {
  return submit(make_change(msg::OP_REVERT, 0, to_revision, std::nullopt, teacher), timeout);
}

void StoreClient::add_async(core::DecisionPoint point, const core::ObservedState& state,
                            core::Choice choice, std::uint32_t author_robot,
                            const std::string& teacher, core::CorrectionKind kind) {
  auto sample = make_add(point, state, choice, author_robot, teacher, kind);
  sample.client_id(client_id_);
  sample.incarnation(incarnation_);
  sample.request_id(next_request_id());
  if (outbox_) {
    const OutboxEntry entry{incarnation_,
                            sample.request_id(),
                            options_.clock->now_ns(),
                            point,
                            state,
                            choice,
                            author_robot,
                            teacher,
                            kind};
    // On disk before the caller goes on (and the robot executes the revision).
    if (auto added = outbox_->add(entry); !added) spdlog::error("{}", added.error().message);
  }
  {
    std::lock_guard lock(mutex_);
    async_.emplace(RequestKey{sample.incarnation(), sample.request_id()},
                   AsyncEntry{std::move(sample), Clock::now(), options_.retry_interval});
  }
  changed_.notify_all();
}

std::size_t StoreClient::pending() const {
  std::lock_guard lock(mutex_);
  return async_.size();
}

bool StoreClient::wait_idle(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(
      lock, timeout, [&] { return async_.empty() && to_journal_.empty() && journaling_ == 0; });
}

void StoreClient::async_loop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    if (!to_journal_.empty()) {
      const auto answered = std::exchange(to_journal_, {});
      journaling_ = answered.size();
      lock.unlock();
      journal_done(answered);
      lock.lock();
      journaling_ = 0;
      changed_.notify_all();
      continue;
    }
    const auto now = Clock::now();
    auto wake = now + std::chrono::milliseconds(500);
    std::vector<msg::CorrectionSubmit> due;
    for (auto& [id, entry] : async_) {
      if (entry.next_send <= now) {
        due.push_back(entry.sample);
        entry.next_send = now + entry.interval;
        entry.interval = std::min(entry.interval * 2, options_.max_retry_interval);
      }
      wake = std::min(wake, entry.next_send);
    }
    if (!due.empty()) {
      lock.unlock();
      for (const auto& sample : due) {
        if (!writer_.write(sample)) spdlog::debug("asynchronous submission not written; retrying");
      }
      lock.lock();
      continue;
    }
    changed_.wait_until(lock, wake);
  }
}

// ---------------------------------------------------------------- StoreStatusMonitor

// Reachability and incarnations come from the samples, not from liveliness events:
// Fast DDS 2.9.1 reports a MANUAL_BY_TOPIC writer as alive only to the first reader of
// a participant that matches it, so a second monitor in the same process (a robot has
// three) never saw alive_count rise and never caught up. The store publishes every
// 500 ms, so freshness alone tells a silent store within kStatusFreshness; a liveliness
// loss, when reported, only says so sooner.
StoreStatusMonitor::StoreStatusMonitor(dds::Participant& participant)
    : reader_(
          participant, dds::kStoreStatusTopic, dds::kStatusReaderProfile,
          [this](const msg::StoreStatus& status, const eprosima::fastdds::dds::SampleInfo& info) {
            on_status(status, info.publication_handle);
          },
          [this](const eprosima::fastdds::dds::LivelinessChangedStatus& status) {
            // Under the mutex: wait_reachable checks under it, so a change made between
            // its check and its sleep would otherwise be a lost wakeup.
            {
              std::lock_guard lock(mutex_);
              const bool fell = status.alive_count_change < 0 || status.not_alive_count_change > 0;
              if (status.alive_count == 0 && fell) lost_ = true;
            }
            changed_.notify_all();
          }) {}

void StoreStatusMonitor::on_status(const msg::StoreStatus& status,
                                   const eprosima::fastrtps::rtps::InstanceHandle_t& writer) {
  {
    std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    // A store becomes reachable: the first status, a new writer (a restarted store),
    // or a store heard again after a silence or a lost liveliness (stopped and
    // continued, or cut off and reconnected). Live sets catch up on each.
    const bool back = last_ && (now - last_received_ > kStatusFreshness || lost_);
    if (!last_ || writer != last_writer_ || back) incarnations_.fetch_add(1);
    last_ = status;
    last_writer_ = writer;
    last_received_ = now;
    lost_ = false;
  }
  changed_.notify_all();
}

bool StoreStatusMonitor::fresh_locked() const {
  return last_.has_value() && !lost_ && Clock::now() - last_received_ <= kStatusFreshness;
}

bool StoreStatusMonitor::reachable() const {
  std::lock_guard lock(mutex_);
  return fresh_locked();
}

std::uint64_t StoreStatusMonitor::revision() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->revision() : 0;
}

std::uint32_t StoreStatusMonitor::live_count() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->live_count() : 0;
}

std::uint32_t StoreStatusMonitor::store_id() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->store_id() : 0;
}

std::uint64_t StoreStatusMonitor::store_uuid() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->store_uuid() : 0;
}

std::string StoreStatusMonitor::engine() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->engine().to_string() : std::string();
}

std::string StoreStatusMonitor::location() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->location().to_string() : std::string();
}

bool StoreStatusMonitor::quorum() const {
  std::lock_guard lock(mutex_);
  return !last_ || last_->engine().size() == 0 || last_->quorum();
}

std::string StoreStatusMonitor::gateway() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->gateway().to_string() : std::string();
}

std::string StoreStatusMonitor::health() const {
  std::lock_guard lock(mutex_);
  if (!last_) return "unknown";
  switch (last_->health()) {
    case msg::STORE_HEALTHY:
      return "healthy";
    case msg::STORE_DEGRADED:
      return "degraded";
    case msg::STORE_STOPPING:
      return "stopping";
    case msg::STORE_UNHEALTHY:
      return "unhealthy";
  }
  return "unknown";
}

std::string StoreStatusMonitor::reason() const {
  std::lock_guard lock(mutex_);
  return last_ ? last_->reason().to_string() : std::string();
}

bool StoreStatusMonitor::wait_reachable(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return fresh_locked(); });
}

// ---------------------------------------------------------------- LiveCorrectionSet

LiveCorrectionSet::LiveCorrectionSet(dds::Participant& participant, std::uint32_t client_id,
                                     const core::DecisionConfig& config, std::string cache_path,
                                     LiveSetOptions options)
    : client_id_(client_id),
      incarnation_(dds::random_incarnation()),
      config_(config),
      cache_path_(std::move(cache_path)),
      options_(options),
      db_(config),
      approvals_db_(config),
      approvals_(*this),
      status_(participant),
      catch_up_writer_(participant, dds::kCatchUpTopic, dds::kCommandWriterProfile),
      catch_up_reader_(
          participant, dds::kCatchUpCorrectionsTopic, dds::kCommandReaderProfile,
          [this](const msg::CatchUpCorrection& sample, const auto& /*info*/) {
            on_correction(sample.version());
          },
          {}, client_id),
      reply_reader_(
          participant, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
          [this](const msg::CorrectionReply& reply, const auto& /*info*/) { on_reply(reply); }, {},
          client_id),
      reader_(
          participant, dds::kCorrectionsTopic, dds::kCorrectionsReaderProfile,
          [this](const msg::Correction& sample, const auto& /*info*/) { on_correction(sample); }) {
  if (client_id == 0) throw std::invalid_argument("client_id must not be 0");
  options_.validate();
  if (!cache_path_.empty()) load_cache();
  thread_ = std::thread([this] { background_loop(); });
}

namespace {

// Copies a cache that was not read whole before it is rewritten with less; false (and
// logged) if the copy failed.
bool keep_refused_cache(const std::string& path) {
  const std::string kept = path + ".rejected-" + std::to_string(std::time(nullptr));
  std::error_code ec;
  std::filesystem::copy_file(path, kept, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) {
    spdlog::error(
        "corrections cache {}: cannot keep a copy as {}: {}; the cache will not be "
        "written",
        path, kept, ec.message());
    return false;
  }
  spdlog::warn("corrections cache {}: the file as read is kept as {}", path, kept);
  return true;
}

}  // namespace

void LiveCorrectionSet::load_cache() {
  if (std::error_code ec; !std::filesystem::exists(cache_path_, ec)) return;  // first start
  auto cached = formats::read_corrections_file(cache_path_, config_, formats::BadEntries::kSkip);
  if (!cached) {
    spdlog::warn("corrections cache not used: {}", cached.error().message);
    if (!keep_refused_cache(cache_path_)) cache_path_.clear();
    return;
  }
  for (const auto& skipped : cached.value().skipped) {
    spdlog::warn("corrections cache: entry left out: {}", skipped);
  }
  if (!cached.value().skipped.empty() && !keep_refused_cache(cache_path_)) cache_path_.clear();
  std::lock_guard lock(mutex_);
  // Samples may already have arrived. From another store: they win, the cache goes.
  if (!newest_.empty() && store_uuid_ != cached.value().store_uuid) {
    spdlog::info("corrections cache {} is of store {:x}, not {:x}: not used", cache_path_,
                 cached.value().store_uuid, store_uuid_);
    return;
  }
  store_uuid_ = cached.value().store_uuid;
  for (const auto& c : cached.value().corrections) {
    // The newest version wins.
    if (auto it = newest_.find(c.id); it == newest_.end() || it->second.revision < c.revision) {
      (void)apply_locked(c);
    }
  }
  if (cached.value().revision > revision_.load()) revision_.store(cached.value().revision);
  absorb_ahead_locked();
  spdlog::info("corrections cache {}: {} corrections at revision {} of store {:x}", cache_path_,
               cached.value().corrections.size(), cached.value().revision, store_uuid_);
}

LiveCorrectionSet::~LiveCorrectionSet() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();  // it writes the cache one last time
}

std::uint64_t LiveCorrectionSet::store_uuid() const {
  std::lock_guard lock(mutex_);
  return store_uuid_;
}

bool LiveCorrectionSet::apply_locked(const core::Correction& correction) {
  // Each database keeps its own kind and drops the id from the other's view.
  auto applied = db_.apply(correction);
  if (applied) applied = approvals_db_.apply(correction);
  if (!applied) {
    spdlog::warn("correction {} not applied: {}", correction.id, applied.error().message);
    return false;
  }
  newest_[correction.id] = correction;
  dirty_ = true;
  return true;
}

void LiveCorrectionSet::note_revision_locked(std::uint64_t revision) {
  const std::uint64_t contiguous = revision_.load();
  if (revision <= contiguous) return;
  if (revision > contiguous + 1) {
    // Bounded: a peer sending made-up revisions cannot grow it without end; the
    // highest are forgotten first (a catch-up brings back what is real).
    ahead_.insert(revision);
    if (ahead_.size() > kMaxAhead) ahead_.erase(std::prev(ahead_.end()));
    return;
  }
  revision_.store(revision);
  absorb_ahead_locked();
}

void LiveCorrectionSet::absorb_ahead_locked() {
  std::uint64_t contiguous = revision_.load();
  while (!ahead_.empty() && *ahead_.begin() <= contiguous + 1) {
    contiguous = std::max(contiguous, *ahead_.begin());
    ahead_.erase(ahead_.begin());
  }
  revision_.store(contiguous);
}

bool LiveCorrectionSet::gap_overdue_locked(std::chrono::steady_clock::time_point now) {
  // The status may name another store for a moment (follow_store_locked switches);
  // only the followed store's revision says what is missing.
  const bool followed = status_.reachable() && status_.store_uuid() == store_uuid_;
  const std::uint64_t store_revision = followed ? status_.revision() : 0;
  const bool status_ahead = store_revision > revision_.load();
  // A version ahead of what the store says it has is no evidence yet (the status
  // lags by up to its period); one the store has committed is.
  const bool missing_before = !ahead_.empty() && *ahead_.begin() <= store_revision;
  if (!status_ahead && !missing_before) {
    gap_since_.reset();
    return false;
  }
  if (!gap_since_) gap_since_ = now;
  return now - *gap_since_ >= options_.gap_grace;
}

bool LiveCorrectionSet::accepts_version_locked(std::uint64_t uuid) {
  if (uuid == 0 || uuid == store_uuid_) return true;  // 0: a store older than store_uuid
  if (store_uuid_ == 0 && newest_.empty() && revision_.load() == 0) {
    store_uuid_ = uuid;  // nothing held yet: this is the store to follow
    return true;
  }
  // Another store's version: only its status makes this set switch (and then
  // catch up from 0), so that a stray old version cannot flip it back and forth.
  return false;
}

void LiveCorrectionSet::follow_store_locked(std::uint64_t uuid) {
  if (uuid == 0 || uuid == store_uuid_) return;
  if (store_uuid_ == 0 && newest_.empty() && revision_.load() == 0) {
    store_uuid_ = uuid;
    return;
  }
  spdlog::warn(
      "store identity {:x} is not {:x}, whose {} corrections up to revision {} this set holds: "
      "dropping them and catching up from revision 0",
      uuid, store_uuid_, newest_.size(), revision_.load());
  newest_.clear();
  db_.clear();
  approvals_db_.clear();
  revision_.store(0);
  ahead_.clear();
  gap_since_.reset();
  store_uuid_ = uuid;
  catch_up_from_zero_ = true;
  catch_up_request_ = 0;  // an answer to an older request no longer counts
  if (sync_request_ != 0) {
    sync_request_ = 0;
    sync_sent_ = sync_done_;  // the waiting sync is asked again, of this store
  }
  sync_paging_ = false;
  dirty_ = true;
}

void LiveCorrectionSet::on_correction(const msg::Correction& sample) {
  auto parsed = dds::from_msg(sample, config_);
  if (!parsed) {
    spdlog::warn("bad correction sample dropped: {}", parsed.error().message);
    return;
  }
  const auto& correction = parsed.value();
  std::function<void(const core::Correction&)> hook;
  {
    std::lock_guard lock(mutex_);
    if (!accepts_version_locked(sample.store_uuid())) return;
    // Known, whatever becomes of it: a version that cannot be applied here would be
    // refused again, so asking for it again would not help.
    note_revision_locked(correction.revision);
    if (auto it = newest_.find(correction.id);
        it != newest_.end() && it->second.revision >= correction.revision) {
      return;  // a republished or older version
    }
    if (!apply_locked(correction)) return;
    if (correction.kind == core::CorrectionKind::kCorrection) hook = hook_;
  }
  // The hook first: whoever waits for this revision then sees what the hook did.
  if (hook) hook(correction);
  changed_.notify_all();
}

void LiveCorrectionSet::on_reply(const msg::CorrectionReply& reply) {
  if (reply.client_id() != client_id_ || reply.incarnation() != incarnation_) return;
  {
    std::lock_guard lock(mutex_);
    if (reply.request_id() != catch_up_request_) return;
    // The store could not read (storage error): the request stays outstanding and is
    // sent again after catch_up_retry; nothing is known up to reply.revision().
    if (reply.status() == msg::REPLY_RETRY_LATER) {
      spdlog::debug("catch-up refused for now: {}", reply.reason());
      return;
    }
    catch_up_request_ = 0;
    // One page of a long catch-up (the store sends at most a page per request):
    // ask for the next one at once.
    catch_up_more_ = reply.more();
    if (catch_up_more_) catch_up_next_from_ = reply.revision();
    const bool sync = sync_request_ != 0 && reply.request_id() == sync_request_;
    if (sync) {
      sync_request_ = 0;
      sync_paging_ = catch_up_more_;
    }
    if (sync && !catch_up_more_) {
      // The store's revision when it answered: what the caller waits for. The versions
      // come on other topics and may land after this reply, so revision_ advances only
      // as they are applied (a version replaced since is brought by the gap's catch-up).
      sync_target_ = reply.revision();
      sync_done_ = sync_sent_;
      gap_since_.reset();
      catch_ups_.fetch_add(1);
    } else if (!catch_up_more_) {
      // The store sent every change up to reply.revision(): all of them are known.
      // (Its versions come on another topic and may land just after this reply; each
      // is applied when it does.)
      if (reply.revision() > revision_.load()) revision_.store(reply.revision());
      absorb_ahead_locked();  // and over what had arrived ahead of it
      gap_since_.reset();
      catch_ups_.fetch_add(1);
    }
  }
  spdlog::debug("catch-up answered at store revision {}{}", reply.revision(),
                reply.more() ? ", more to come" : "");
  changed_.notify_all();
}

void LiveCorrectionSet::send_catch_up_locked(std::unique_lock<std::mutex>& lock, bool for_sync) {
  // A retry of the sync's request, or the next page of its catch-up, still answers it.
  const bool sync = for_sync || (sync_request_ != 0 && catch_up_request_ == sync_request_) ||
                    (catch_up_more_ && sync_paging_);
  msg::CatchUpRequest request;
  request.client_id(client_id_);
  request.incarnation(incarnation_);
  request.request_id(next_request_id_.fetch_add(1));
  // The next page starts where the last one ended, not at the highest revision
  // seen: the shared topic may already have brought newer ones.
  request.from_revision(catch_up_from_zero_ ? 0
                        : catch_up_more_    ? catch_up_next_from_
                                            : revision_.load());
  catch_up_from_zero_ = false;
  catch_up_more_ = false;
  catch_up_request_ = request.request_id();
  catch_up_sent_ = Clock::now();
  if (sync) sync_request_ = request.request_id();
  if (for_sync) sync_sent_ = sync_asked_;
  sync_paging_ = false;
  lock.unlock();
  if (!catch_up_writer_.write(request)) spdlog::debug("catch-up request not written");
  lock.lock();
}

// Only the background thread calls this: one writer, so "<cache>.tmp" is never
// written by two threads at once.
void LiveCorrectionSet::write_cache_locked(std::unique_lock<std::mutex>& lock) {
  formats::CorrectionsFile file;
  file.revision = revision_.load();
  file.store_uuid = store_uuid_;
  for (const auto& [id, c] : newest_) {
    if (c.live) file.corrections.push_back(c);
  }
  dirty_ = false;
  lock.unlock();
  auto written = formats::write_corrections_file(cache_path_, file);
  if (!written) spdlog::error("corrections cache: {}", written.error().message);
  lock.lock();
  last_write_error_ = written ? std::nullopt : std::optional<Error>(written.error());
}

void LiveCorrectionSet::background_loop() {
  std::uint64_t seen_incarnations = 0;
  auto last_cache_write = Clock::now() - options_.cache_write_interval;
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait_for(lock, std::chrono::milliseconds(50));
    const auto now = Clock::now();
    const bool stopping = stopping_;
    if (!stopping) {
      // The status names the store even when it holds no correction to send.
      if (status_.reachable()) follow_store_locked(status_.store_uuid());
      // A store came up (first start or restart): ask for every change we missed.
      const std::uint64_t incarnations = status_.incarnations();
      const bool new_store = incarnations != seen_incarnations && status_.reachable();
      const bool retry = catch_up_request_ != 0 && now - catch_up_sent_ >= options_.catch_up_retry;
      // A missing revision, once no catch-up is on its way, is asked for.
      const bool gap = gap_overdue_locked(now) && catch_up_request_ == 0 && !catch_up_more_;
      if ((new_store || retry || gap || catch_up_from_zero_ || catch_up_more_) &&
          catch_up_writer_.matched() > 0) {
        if (gap) {
          spdlog::debug(
              "revision {} is the last contiguous one ({} ahead, store at {}): catching up",
              revision_.load(), ahead_.size(), status_.revision());
          gap_since_.reset();
        }
        seen_incarnations = incarnations;
        send_catch_up_locked(lock);
      } else if (sync_asked_ > sync_sent_ && catch_up_request_ == 0 && !catch_up_more_ &&
                 catch_up_writer_.matched() > 0) {
        send_catch_up_locked(lock, true);
      }
    }
    const std::uint64_t flush = flush_requested_;
    const bool due = dirty_ && now - last_cache_write >= options_.cache_write_interval;
    if (!cache_path_.empty() && (due || flush != flush_done_ || stopping)) {
      write_cache_locked(lock);
      last_cache_write = now;
    }
    flush_done_ = flush;
    if (flush != 0) changed_.notify_all();
    if (stopping) break;
  }
}

Result<void> LiveCorrectionSet::flush_cache() {
  if (cache_path_.empty()) return Error{"no cache path configured"};
  std::unique_lock lock(mutex_);
  const std::uint64_t ticket = ++flush_requested_;
  changed_.notify_all();
  if (!changed_.wait_for(lock, std::chrono::seconds(10),
                         [&] { return flush_done_ >= ticket || stopping_; })) {
    return Error{"corrections cache: not written within 10 s"};
  }
  if (last_write_error_) return *last_write_error_;
  return ok_result();
}

std::optional<core::Match> LiveCorrectionSet::best_match(core::DecisionPoint point,
                                                         const core::ObservedState& state) const {
  std::lock_guard lock(mutex_);
  return db_.best_match(point, state);
}

std::size_t LiveCorrectionSet::size() const {
  std::lock_guard lock(mutex_);
  return db_.size();
}

std::size_t LiveCorrectionSet::size(core::DecisionPoint point) const {
  std::lock_guard lock(mutex_);
  return db_.size(point);
}

bool LiveCorrectionSet::wait_for_revision(std::uint64_t revision,
                                          std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return revision_.load() >= revision; });
}

bool LiveCorrectionSet::sync_with_store(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  std::unique_lock lock(mutex_);
  const std::uint64_t ticket = ++sync_asked_;
  changed_.notify_all();  // the background thread sends the request
  if (!changed_.wait_until(lock, deadline, [&] { return sync_done_ >= ticket || stopping_; }) ||
      stopping_) {
    return false;
  }
  const std::uint64_t target = sync_target_;
  return changed_.wait_until(lock, deadline, [&] { return revision_.load() >= target; });
}

std::vector<core::Correction> LiveCorrectionSet::snapshot() const {
  std::lock_guard lock(mutex_);
  std::vector<core::Correction> out;
  for (const auto& [id, c] : newest_) {
    if (c.live && c.kind == core::CorrectionKind::kCorrection) out.push_back(c);
  }
  return out;
}

std::size_t LiveCorrectionSet::approval_count() const {
  std::lock_guard lock(mutex_);
  return approvals_db_.size();
}

std::optional<core::Match> LiveCorrectionSet::Approvals::nearest_disagreeing(
    core::DecisionPoint point, const core::ObservedState& state, const core::Choice& choice) const {
  std::lock_guard lock(set_.mutex_);
  return set_.approvals_db_.nearest_disagreeing(point, state, choice);
}

void LiveCorrectionSet::on_change(std::function<void(const core::Correction&)> hook) {
  std::lock_guard lock(mutex_);
  hook_ = std::move(hook);
}

}  // namespace cdemo::store_client
