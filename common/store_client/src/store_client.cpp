#include "cdemo/store_client/store_client.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/formats/json_formats.hpp"

namespace cdemo::store_client {

namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t clock_based_request_id() { return dds::wall_clock_ns() / 1000; }

SubmitOutcome outcome_from(const msg::CorrectionReply& reply) {
  SubmitOutcome out;
  switch (reply.status()) {
    case msg::REPLY_COMMITTED:
      out.status = SubmitOutcome::Status::kCommitted;
      break;
    case msg::REPLY_DUPLICATE:
      out.status = SubmitOutcome::Status::kDuplicate;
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
}

// ---------------------------------------------------------------- StoreClient

StoreClient::StoreClient(dds::Participant& participant, std::uint32_t client_id,
                         const core::DecisionConfig& config, ClientOptions options)
    : client_id_(client_id),
      config_(config),
      options_(options),
      next_request_id_(options.first_request_id != 0 ? options.first_request_id
                                                     : clock_based_request_id()),
      writer_(participant, dds::kCorrectionSubmitTopic, dds::kCommandWriterProfile),
      // Only this client's replies; the writer filters, so others' never arrive.
      reader_(
          participant, dds::kCorrectionReplyTopic, dds::kCommandReaderProfile,
          [this](const msg::CorrectionReply& reply, const auto& /*info*/) { on_reply(reply); }, {},
          client_id) {
  if (client_id == 0) throw std::invalid_argument("client_id must not be 0");
  config_.validate();
  options_.validate();
  async_thread_ = std::thread([this] { async_loop(); });
}

StoreClient::~StoreClient() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    for (auto& [id, waiter] : waiting_) waiter->answered.notify_all();
  }
  changed_.notify_all();
  async_thread_.join();
  if (!async_.empty()) {
    spdlog::warn("store client {}: {} asynchronous submissions were never answered", client_id_,
                 async_.size());
  }
}

std::uint64_t StoreClient::next_request_id() { return next_request_id_.fetch_add(1); }

bool StoreClient::wait_for_store(std::chrono::milliseconds timeout) const {
  const auto deadline = Clock::now() + timeout;
  while (writer_.matched() == 0 || reader_.matched() == 0) {
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void StoreClient::on_reply(const msg::CorrectionReply& reply) {
  if (reply.client_id() != client_id_) return;
  std::lock_guard lock(mutex_);
  if (auto it = waiting_.find(reply.request_id()); it != waiting_.end()) {
    if (!it->second->outcome) {
      it->second->outcome = outcome_from(reply);
      it->second->answered.notify_one();
    }
    return;
  }
  if (auto async = async_.find(reply.request_id()); async != async_.end()) {
    const auto outcome = outcome_from(reply);
    if (!outcome.accepted()) {
      spdlog::warn("store client {}: asynchronous submission {} rejected: {}", client_id_,
                   reply.request_id(), outcome.reason);
    }
    async_.erase(async);
  } else {
    return;
  }
  changed_.notify_all();
}

SubmitOutcome StoreClient::submit(msg::CorrectionSubmit sample, std::chrono::milliseconds timeout) {
  sample.client_id(client_id_);
  if (sample.request_id() == 0) sample.request_id(next_request_id());
  const std::uint64_t request_id = sample.request_id();
  auto waiter = std::make_shared<Waiter>();
  std::unique_lock lock(mutex_);
  waiting_[request_id] = waiter;
  const auto deadline = Clock::now() + timeout;
  auto interval = options_.retry_interval;
  while (!waiter->outcome) {
    lock.unlock();
    // A write fails only when the history is full; the retry below covers that too.
    if (!writer_.write_once(sample))
      spdlog::debug("submission {} not written; will retry", request_id);
    lock.lock();
    const auto next = std::min(deadline, Clock::now() + interval);
    waiter->answered.wait_until(lock, next,
                                [&] { return waiter->outcome.has_value() || stopping_; });
    if (waiter->outcome || stopping_ || Clock::now() >= deadline) break;
    interval = std::min(interval * 2, options_.max_retry_interval);
  }
  waiting_.erase(request_id);
  if (waiter->outcome) return *waiter->outcome;
  SubmitOutcome timed_out;
  timed_out.reason = "no reply from the store within " + std::to_string(timeout.count()) + " ms";
  return timed_out;
}

msg::CorrectionSubmit StoreClient::make_add(core::DecisionPoint point,
                                            const core::ObservedState& state, core::Choice choice,
                                            std::uint32_t author_robot,
                                            const std::string& teacher) {
  msg::CorrectionSubmit sample;
  sample.op(msg::OP_ADD);
  sample.point(dds::to_msg(point));
  sample.state(dds::to_msg(state));
  sample.choice(dds::to_msg(choice));
  sample.author_robot(author_robot);
  sample.teacher_id(checked_teacher(teacher));
  return sample;
}

SubmitOutcome StoreClient::add(core::DecisionPoint point, const core::ObservedState& state,
                               core::Choice choice, std::uint32_t author_robot,
                               const std::string& teacher, std::chrono::milliseconds timeout) {
  return submit(make_add(point, state, choice, author_robot, teacher), timeout);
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
                            const std::string& teacher) {
  auto sample = make_add(point, state, choice, author_robot, teacher);
  sample.client_id(client_id_);
  sample.request_id(next_request_id());
  {
    std::lock_guard lock(mutex_);
    async_.emplace(sample.request_id(),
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
  return changed_.wait_for(lock, timeout, [&] { return async_.empty(); });
}

void StoreClient::async_loop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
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
        if (!writer_.write_once(sample))
          spdlog::debug("asynchronous submission not written; retrying");
      }
      lock.lock();
      continue;
    }
    changed_.wait_until(lock, wake);
  }
}

// ---------------------------------------------------------------- StoreStatusMonitor

StoreStatusMonitor::StoreStatusMonitor(dds::Participant& participant)
    : reader_(
          participant, dds::kStoreStatusTopic, dds::kStatusReaderProfile,
          [this](const msg::StoreStatus& status, const auto& /*info*/) {
            {
              std::lock_guard lock(mutex_);
              last_ = status;
            }
            changed_.notify_all();
          },
          [this](const eprosima::fastdds::dds::LivelinessChangedStatus& status) {
            alive_.store(status.alive_count);
            if (status.alive_count_change > 0) incarnations_.fetch_add(1);
            changed_.notify_all();
          }) {}

bool StoreStatusMonitor::reachable() const {
  std::lock_guard lock(mutex_);
  return last_.has_value() && alive_.load() > 0;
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

bool StoreStatusMonitor::wait_reachable(std::chrono::milliseconds timeout) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return last_.has_value() && alive_.load() > 0; });
}

// ---------------------------------------------------------------- LiveCorrectionSet

LiveCorrectionSet::LiveCorrectionSet(dds::Participant& participant, std::uint32_t client_id,
                                     const core::DecisionConfig& config, std::string cache_path,
                                     LiveSetOptions options)
    : client_id_(client_id),
      config_(config),
      cache_path_(std::move(cache_path)),
      options_(options),
      db_(config),
      next_request_id_(clock_based_request_id()),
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
  for (const auto& c : cached.value().corrections) {
    // Samples may already have arrived; the newest version wins.
    if (auto it = newest_.find(c.id); it == newest_.end() || it->second.revision < c.revision) {
      apply_locked(c);
    }
  }
  if (cached.value().revision > revision_.load()) revision_.store(cached.value().revision);
  spdlog::info("corrections cache {}: {} corrections at revision {}", cache_path_,
               cached.value().corrections.size(), cached.value().revision);
}

LiveCorrectionSet::~LiveCorrectionSet() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  thread_.join();
  if (!cache_path_.empty()) {
    if (auto written = flush_cache(); !written) {
      spdlog::error("corrections cache: {}", written.error().message);
    }
  }
}

void LiveCorrectionSet::apply_locked(const core::Correction& correction) {
  newest_[correction.id] = correction;
  if (auto applied = db_.apply(correction); !applied) {
    spdlog::warn("correction {} not applied: {}", correction.id, applied.error().message);
  }
  if (correction.revision > revision_.load()) revision_.store(correction.revision);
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
    if (auto it = newest_.find(correction.id);
        it != newest_.end() && it->second.revision >= correction.revision) {
      return;  // a republished or older version
    }
    apply_locked(correction);
    hook = hook_;
  }
  // The hook first: whoever waits for this revision then sees what the hook did.
  if (hook) hook(correction);
  changed_.notify_all();
}

void LiveCorrectionSet::on_reply(const msg::CorrectionReply& reply) {
  if (reply.client_id() != client_id_) return;
  {
    std::lock_guard lock(mutex_);
    if (reply.request_id() != catch_up_request_) return;
    catch_up_request_ = 0;
  }
  catch_ups_.fetch_add(1);
  spdlog::debug("catch-up answered at store revision {}", reply.revision());
  changed_.notify_all();
}

void LiveCorrectionSet::background_loop() {
  std::uint64_t seen_incarnations = 0;
  auto last_cache_write = Clock::now() - options_.cache_write_interval;
  auto catch_up_sent = Clock::now();
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    changed_.wait_for(lock, std::chrono::milliseconds(50));
    if (stopping_) break;
    const auto now = Clock::now();
    // A store came up (first start or restart): ask for every change we missed.
    const std::uint64_t incarnations = status_.incarnations();
    const bool new_store = incarnations != seen_incarnations && status_.reachable();
    const bool retry = catch_up_request_ != 0 && now - catch_up_sent >= options_.catch_up_retry;
    if ((new_store || retry) && catch_up_writer_.matched() > 0) {
      seen_incarnations = incarnations;
      msg::CatchUpRequest request;
      request.client_id(client_id_);
      request.request_id(next_request_id_.fetch_add(1));
      request.from_revision(revision_.load());
      catch_up_request_ = request.request_id();
      catch_up_sent = now;
      lock.unlock();
      if (!catch_up_writer_.write_once(request)) spdlog::debug("catch-up request not written");
      lock.lock();
    }
    if (dirty_ && !cache_path_.empty() && now - last_cache_write >= options_.cache_write_interval) {
      formats::CorrectionsFile file;
      file.revision = revision_.load();
      for (const auto& [id, c] : newest_) {
        if (c.live) file.corrections.push_back(c);
      }
      dirty_ = false;
      last_cache_write = now;
      lock.unlock();
      if (auto written = formats::write_corrections_file(cache_path_, file); !written) {
        spdlog::error("corrections cache: {}", written.error().message);
      }
      lock.lock();
    }
  }
}

Result<void> LiveCorrectionSet::flush_cache() {
  if (cache_path_.empty()) return Error{"no cache path configured"};
  formats::CorrectionsFile file;
  {
    std::lock_guard lock(mutex_);
    file.revision = revision_.load();
    for (const auto& [id, c] : newest_) {
      if (c.live) file.corrections.push_back(c);
    }
    dirty_ = false;
  }
  return formats::write_corrections_file(cache_path_, file);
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

std::vector<core::Correction> LiveCorrectionSet::snapshot() const {
  std::lock_guard lock(mutex_);
  std::vector<core::Correction> out;
  for (const auto& [id, c] : newest_) {
    if (c.live) out.push_back(c);
  }
  return out;
}

void LiveCorrectionSet::on_change(std::function<void(const core::Correction&)> hook) {
  std::lock_guard lock(mutex_);
  hook_ = std::move(hook);
}

}  // namespace cdemo::store_client
