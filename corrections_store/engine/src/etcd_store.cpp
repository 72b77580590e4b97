#include "cdemo/store/etcd_store.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <random>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <unordered_map>

#include "cdemo/core/free_space.hpp"
#include "cdemo/store/change_logic.hpp"
#include "etcd_codec.hpp"

namespace cdemo::store {

namespace codec = etcd_codec;
using etcd::CallStatus;
using etcd::Compare;
using etcd::Op;

namespace {

constexpr int kMaxAttempts = 8;
constexpr std::int64_t kPage = 1000;
constexpr const char* kNoSpace = "the etcd cluster is out of space";

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::uint64_t random_u64() {
  std::random_device device;
  for (;;) {
    const auto v =
        (static_cast<std::uint64_t>(device()) << 32U) ^ static_cast<std::uint64_t>(device());
    if (v != 0) return v;
  }
}

std::string no_space_reason(const std::string& message) {
  return std::string(kNoSpace) + " (" + message +
         "; an operator compacts and defragments it, then disarms the alarm)";
}

std::uint64_t trailing_number(const std::string& key) {
  const auto slash = key.rfind('/');
  return std::stoull(key.substr(slash + 1));
}

}  // namespace

void EtcdStoreOptions::validate() const {
  client.validate();
  if (prefix.empty() || prefix.back() != '/') {
    throw std::invalid_argument("etcd prefix: must end with '/' (got '" + prefix + "')");
  }
  if (max_txn_ops < 8) throw std::invalid_argument("max_txn_ops must be >= 8");
  if (max_requests_per_txn < 1 || max_requests_per_txn + 2 > max_txn_ops) {
    throw std::invalid_argument("max_requests_per_txn must be in [1, max_txn_ops - 2]");
  }
  if (max_txn_bytes < (64U << 10)) throw std::invalid_argument("max_txn_bytes must be >= 64 KiB");
  decision.validate();
}

// The state of one group's commit: its changes, seen by its later requests, and what
// the conflict index and pairs looked like before (undone when the Txn fails).
struct EtcdStore::Batch {
  std::unordered_map<std::uint64_t, core::Correction> overlay;
  logic::BatchRequests requests;
  HeadState head;
  std::vector<std::pair<core::Correction, ChangeOp>> versions;
  std::vector<StoredRequest> records;
  std::vector<std::pair<std::uint64_t, std::optional<core::Correction>>> index_before;
  std::map<std::uint64_t, std::set<std::uint64_t>> adjacent_before;
  std::uint64_t nonce = 0;
  std::int64_t committed_mod = 0;
  bool wrote = false;
  ChangeOp op = ChangeOp::kAdd;  // of the request being written
};

EtcdStore::EtcdStore(EtcdStoreOptions options)
    : options_(std::move(options)),
      index_(options_.decision),
      first_nonce_(random_u64() >> 1U),
      nonce_seed_(first_nonce_) {}

EtcdStore::~EtcdStore() = default;

std::string EtcdStore::location() const {
  std::string out;
  for (const auto& e : options_.client.endpoints) out += (out.empty() ? "" : ",") + e;
  return out + " prefix " + options_.prefix;
}

std::string EtcdStore::key(const char* kind, std::uint64_t n) const {
  return options_.prefix + kind + codec::padded(n);
}
std::string EtcdStore::version_key(std::uint64_t revision) const { return key("v/", revision); }
std::string EtcdStore::history_key(std::uint64_t id, std::uint32_t version) const {
  return key("c/", id) + "/" + codec::padded(version, 10);
}
std::string EtcdStore::request_key(const StoredRequest& r) const {
  return key("q/", r.incarnation) + "/" + codec::padded(r.client_id, 10) + "/" +
         codec::padded(r.request_id);
}

Result<std::unique_ptr<EtcdStore>> EtcdStore::open(const EtcdStoreOptions& options) {
  try {
    options.validate();
  } catch (const std::exception& e) {
    return Error{std::string("etcd store options: ") + e.what()};
  }
  std::unique_ptr<EtcdStore> store(new EtcdStore(options));
  auto client = etcd::Client::connect(options.client);
  if (!client) return client.error();
  store->client_ = std::move(client).value();
  auto head = store->create_or_read_head();
  if (!head) return head.error();
  if (auto loaded = store->follow(head.value()); !loaded) return loaded.error();
  // A writer that made a large commit visible and stopped before copying its request
  // records: copied now (else by the first commit).
  if (!options.read_only) (void)store->finish_pending();
  return store;
}

namespace {

codec::Head to_codec(const auto& state, std::uint64_t claim, std::uint64_t nonce) {
  codec::Head h;
  h.revision = state.revision;
  h.next_id = state.next_id;
  h.counters = state.counters;
  h.store_id = state.store_id;
  h.store_uuid = state.store_uuid;
  h.created_ns = state.created_ns;
  h.claim = claim;
  h.writer_nonce = nonce;
  h.pending_nonce = state.pending_nonce;
  return h;
}

}  // namespace

Result<std::uint64_t> EtcdStore::create_or_read_head() {
  const auto where = "etcd " + location();
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    auto read = read_head_until_known();
    if (!read) return Error{where + ": " + read.error().message};
    if (read.value().mod_revision != 0) {
      auto h = codec::decode_head(read.value().value);
      if (!h) return Error{where + ": " + head_key() + ": " + h.error().message};
      head_.revision = h.value().revision;
      head_.counters = h.value().counters;
      head_.store_id = h.value().store_id;
      head_.store_uuid = h.value().store_uuid;
      head_.created_ns = h.value().created_ns;
      head_.pending_nonce = h.value().pending_nonce;
      // next_id and the rest come from the log (follow), which starts from zero.
      head_mod_ = read.value().mod_revision;
      head_.revision = 0;
      head_.next_id = 1;
      head_.counters = StoreCounters{};
      head_.counters.requests = h.value().counters.requests;
      return h.value().revision;
    }
    if (options_.read_only || !options_.create_if_missing) {
      return Error{where + ": no corrections store here (no " + head_key() + " key)"};
    }
    HeadState fresh;
    fresh.store_uuid = random_u64();
    fresh.store_id = static_cast<std::uint32_t>(random_u64() % 0xFFFFFFFEULL) + 1;
    fresh.created_ns = now_ns();
    const auto txn = client_->txn(
        {Compare{head_key(), Compare::Target::kVersion, 0}},
        {Op{Op::Kind::kPut, head_key(), codec::encode_head(to_codec(fresh, 0, 0)), {}}});
    if (txn.status == CallStatus::kNoSpace)
      return Error{where + ": " + no_space_reason(txn.message)};
    if (txn.status == CallStatus::kFailed) return Error{where + ": " + txn.message};
    // Committed, lost to another creator, or unknown: read it back either way.
  }
  return Error{where + ": could not create or read the head"};
}

Result<etcd::KeyValue> EtcdStore::read_head_until_known() const {
  const auto deadline = std::chrono::steady_clock::now() + options_.resolve_timeout;
  std::string last;
  while (true) {
    auto r = client_->range(head_key());
    if (r.status == CallStatus::kOk) {
      if (r.kvs.empty()) return etcd::KeyValue{};
      return r.kvs.front();
    }
    last = r.message;
    if (r.status == CallStatus::kFailed) return Error{last};
    if (std::chrono::steady_clock::now() >= deadline) {
      return Error{"no quorum answered within " + std::to_string(options_.resolve_timeout.count()) +
                   " ms: " + last};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// Each range spans kPage revisions of its own (one version key per revision): etcd
// 3.4 visits every key between a range's start and end whatever its limit
// (treeIndex::Revisions), so paging through an open-ended span cost the square of
// the log (a gateway's opening on 1,000,000 corrections took many minutes).
Result<std::vector<StoredVersion>> EtcdStore::read_log(std::uint64_t from, std::uint64_t to) const {
  std::vector<StoredVersion> out;
  for (std::uint64_t first = from; first <= to;) {
    const std::uint64_t last = std::min<std::uint64_t>(to, first + kPage - 1);
    std::string next = version_key(first);
    const std::string end = version_key(last + 1);
    for (;;) {
      auto r = client_->range(next, end, kPage);
      if (r.status != CallStatus::kOk) return Error{r.message};
      for (const auto& kv : r.kvs) {
        auto v = codec::decode_version(kv.value, options_.decision);
        if (!v) return Error{kv.key + ": " + v.error().message};
        out.push_back(std::move(v).value());
      }
      if (!r.more || r.kvs.empty()) break;
      next = r.kvs.back().key + '\0';
    }
    if (last == to) break;  // (to may be the largest revision)
    first = last + 1;
  }
  return out;
}

// Applies a committed version to the in-memory view: newest, index and pairs.
void EtcdStore::apply_committed(const core::Correction& c) {
  if (newest_.size() < c.id) newest_.resize(c.id);
  auto& slot = newest_[c.id - 1];
  if (slot.revision != 0 && slot.live) {
    index_.erase(c.id);
    for (auto it = pairs_.begin(); it != pairs_.end();) {
      it = (it->first == c.id || it->second == c.id) ? pairs_.erase(it) : std::next(it);
    }
  }
  if (c.live) {
    for (auto other : index_.conflicts(c.point, c.state, c.choice, c.id)) {
      pairs_.insert({std::min(c.id, other), std::max(c.id, other)});
    }
    index_.upsert(c);
  }
  slot = c;
}

Result<void> EtcdStore::follow(std::uint64_t to_revision) {
  if (to_revision <= head_.revision) return ok_result();
  auto log = read_log(head_.revision + 1, to_revision);
  if (!log) return Error{"etcd " + location() + ": reading the log: " + log.error().message};
  for (const auto& v : log.value()) {
    const auto& c = v.correction;
    if (c.revision != head_.revision + 1) {
      return Error{"etcd " + location() + ": the log has revision " + std::to_string(c.revision) +
                   " after " + std::to_string(head_.revision) + " (not contiguous)"};
    }
    auto& n = head_.counters;
    const bool known = c.id <= newest_.size() && newest_[c.id - 1].revision != 0;
    if (!known) ++n.corrections;
    if (known && newest_[c.id - 1].live) {
      (newest_[c.id - 1].point == core::DecisionPoint::kAction ? n.live_action : n.live_dribble) -=
          1;
    }
    if (c.live) (c.point == core::DecisionPoint::kAction ? n.live_action : n.live_dribble) += 1;
    apply_committed(c);
    head_.revision = c.revision;
    head_.next_id = std::max(head_.next_id, c.id + 1);
  }
  head_.counters.conflict_pairs = pairs_.size();
  if (head_.revision != to_revision) {
    return Error{"etcd " + location() + ": the log ends at revision " +
                 std::to_string(head_.revision) + ", the head says " + std::to_string(to_revision)};
  }
  return ok_result();
}

Result<bool> EtcdStore::refresh() {
  auto read = client_->range(head_key());
  if (read.status != CallStatus::kOk) return Error{read.message};
  if (read.kvs.empty()) return Error{"etcd " + location() + ": the head key is gone"};
  const auto& kv = read.kvs.front();
  if (kv.mod_revision == head_mod_) return false;
  auto h = codec::decode_head(kv.value);
  if (!h) return Error{head_key() + ": " + h.error().message};
  if (h.value().store_uuid != head_.store_uuid) {
    return Error{"etcd " + location() + ": another store (uuid changed) is under this prefix"};
  }
  const auto before = head_.revision;
  if (h.value().revision < before) {
    return Error{"etcd " + location() + ": the head went back from revision " +
                 std::to_string(before) + " to " + std::to_string(h.value().revision)};
  }
  if (auto followed = follow(h.value().revision); !followed) return followed.error();
  head_.counters.requests = h.value().counters.requests;
  head_.pending_nonce = h.value().pending_nonce;
  head_mod_ = kv.mod_revision;
  return head_.revision != before;
}

bool EtcdStore::watch_others(std::function<void()> changed) {
  watch_.reset();
  if (!changed) return false;  // stop watching
  watch_ = client_->watch(head_key(), head_mod_.load() + 1,
                          [this, changed = std::move(changed)](const etcd::WatchEvent& event) {
                            if (is_news(event)) changed();
                          });
  return true;
}

// On the watch's thread: whether the event may be another writer's commit.
bool EtcdStore::is_news(const etcd::WatchEvent& event) {
  switch (event.kind) {
    case etcd::WatchEvent::Kind::kPut: {
      // Our own commit or claim (its Txn may answer after the event comes), or one we
      // followed already: nothing to do.
      if (event.revision <= head_mod_.load()) return false;
      const auto h = codec::decode_head(event.value);
      return !(h && (ours(h.value().writer_nonce) || ours(h.value().claim)));
    }
    case etcd::WatchEvent::Kind::kCompacted:
      // What we missed is in our own log keys: refresh() reads them.
      watch_compactions_.fetch_add(1);
      return true;
    case etcd::WatchEvent::Kind::kBroken:
      // Reconnecting: something may have been committed meanwhile.
      return true;
  }
  return true;
}

const core::Correction* EtcdStore::newest(const Batch& batch, std::uint64_t id) const {
  if (auto it = batch.overlay.find(id); it != batch.overlay.end()) return &it->second;
  if (id == 0 || id > newest_.size() || newest_[id - 1].revision == 0) return nullptr;
  return &newest_[id - 1];
}

// ------------------------------------------------------------ the change logic
// Decided by change_logic.cpp, as for SQLite, over this view of the in-memory state.

struct EtcdStore::View final : logic::BatchView {
  View(const EtcdStore& s, Batch& b) : store(s), batch(b) {}
  [[nodiscard]] const core::DecisionConfig& config() const override {
    return store.options_.decision;
  }
  [[nodiscard]] std::uint64_t revision() const override { return batch.head.revision; }
  [[nodiscard]] std::uint64_t next_id() const override { return batch.head.next_id; }
  std::uint64_t take_id() override { return batch.head.next_id++; }
  [[nodiscard]] std::optional<core::Correction> newest(std::uint64_t id) const override {
    const core::Correction* c = store.newest(batch, id);
    return c != nullptr ? std::optional<core::Correction>(*c) : std::nullopt;
  }
  [[nodiscard]] std::optional<std::pair<bool, core::Choice>> live_choice(
      std::uint64_t id) const override {
    const core::Correction* c = store.newest(batch, id);
    if (c == nullptr) return std::nullopt;
    return std::pair{c->live, c->choice};
  }
  // From our log keys, which etcd's compaction never removes.
  [[nodiscard]] std::unordered_map<std::uint64_t, core::Correction> live_set_at(
      std::uint64_t revision) const override {
    auto log = store.read_log(1, revision);
    if (!log) throw std::runtime_error("reading the log: " + log.error().message);
    std::unordered_map<std::uint64_t, core::Correction> then;
    for (auto& v : log.value()) then[v.correction.id] = std::move(v.correction);
    for (auto it = then.begin(); it != then.end();) {
      it = it->second.live ? std::next(it) : then.erase(it);
    }
    return then;
  }
  const EtcdStore& store;
  Batch& batch;
};

// Stages version `v` (its revision set): counters, the conflict index and the pairs
// follow the batch so that its later changes are checked against its earlier ones.
std::vector<std::uint64_t> EtcdStore::write_version(Batch& batch, core::Correction v) {
  const core::Correction* before = newest(batch, v.id);
  auto& n = batch.head.counters;
  if (batch.overlay.find(v.id) == batch.overlay.end()) {
    batch.index_before.emplace_back(v.id, before != nullptr && before->live
                                              ? std::optional<core::Correction>(*before)
                                              : std::nullopt);
  }
  logic::count_version(n, before, v);
  if (before != nullptr && before->live) {
    index_.erase(v.id);
    for (auto it = pairs_.begin(); it != pairs_.end();) {
      if (it->first == v.id || it->second == v.id) {
        batch.adjacent_before[v.id].insert(it->first == v.id ? it->second : it->first);
        it = pairs_.erase(it);
      } else {
        ++it;
      }
    }
  }
  std::vector<std::uint64_t> conflicts;
  if (v.live) {
    conflicts = index_.conflicts(v.point, v.state, v.choice, v.id);
    for (auto other : conflicts) pairs_.insert({std::min(v.id, other), std::max(v.id, other)});
    index_.upsert(v);
  }
  n.conflict_pairs = pairs_.size();
  batch.versions.emplace_back(v, batch.op);
  batch.overlay[v.id] = std::move(v);
  return conflicts;
}

void EtcdStore::undo(Batch& batch) {
  // Pairs: drop every pair of a changed id, then put back the removed ones whose
  // other end is still live as before.
  std::set<std::uint64_t> changed;
  for (const auto& [id, before] : batch.index_before) changed.insert(id);
  for (auto it = pairs_.begin(); it != pairs_.end();) {
    it = (changed.count(it->first) != 0 || changed.count(it->second) != 0) ? pairs_.erase(it)
                                                                           : std::next(it);
  }
  for (auto it = batch.index_before.rbegin(); it != batch.index_before.rend(); ++it) {
    index_.erase(it->first);
    if (it->second) index_.upsert(*it->second);
  }
  for (const auto& [id, others] : batch.adjacent_before) {
    for (auto other : others) pairs_.insert({std::min(id, other), std::max(id, other)});
  }
  batch.index_before.clear();
  batch.adjacent_before.clear();
}

void EtcdStore::plan(Batch& batch, const std::vector<ChangeRequest>& requests,
                     std::vector<ChangeOutcome>& outcomes) {
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const ChangeRequest& r = requests[i];
    ChangeOutcome& out = outcomes[i];
    if (batch.requests.answer_repeat(r, i, outcomes)) continue;
    const auto k = logic::request_key(r);
    StoredRequest record{std::get<0>(k), std::get<1>(k), std::get<2>(k), 0, 0, {}};
    if (auto known = known_.find(request_key(record)); known != known_.end()) {
      out.status = ChangeOutcome::Status::kDuplicate;
      out.revision = known->second.revision;
      out.correction_id = known->second.correction_id;
      out.conflicts = known->second.conflicts;
      continue;
    }
    View view(*this, batch);
    auto versions = logic::versions_for(r, view, now_ns(), out.reason);
    if (!out.reason.empty()) {
      out.status = ChangeOutcome::Status::kRejected;
      continue;
    }
    batch.op = r.op;
    std::vector<std::uint64_t> conflicts;
    for (auto& v : versions) {
      v.revision = ++batch.head.revision;
      conflicts = write_version(batch, v);
    }
    logic::committed(out, r, batch.head.revision, std::move(versions), std::move(conflicts));
    record.revision = out.revision;
    record.correction_id = out.correction_id;
    record.conflicts = out.conflicts;
    batch.records.push_back(record);
    ++batch.head.counters.requests;
    batch.wrote = true;
  }
}

void EtcdStore::make_visible(Batch& batch) {
  for (const auto& [c, op] : batch.versions) {
    if (newest_.size() < c.id) newest_.resize(c.id);
    newest_[c.id - 1] = c;
  }
  head_ = batch.head;
  head_mod_ = batch.committed_mod;
  if (known_.size() > 100000) known_.clear();
  for (const auto& r : batch.records) known_[request_key(r)] = r;
}

// ------------------------------------------------------------ commits

namespace {

struct TxnPlan {
  std::vector<Compare> compares;
  std::vector<Op> success;
  std::vector<Op> failure;
  std::size_t bytes = 0;
  void put(std::string key, std::string value) {
    bytes += key.size() + value.size() + 16;
    success.push_back(Op{Op::Kind::kPut, std::move(key), std::move(value), {}});
  }
};

void retry_later(std::vector<ChangeOutcome>& outcomes, const std::string& reason) {
  for (auto& out : outcomes) {
    out = ChangeOutcome{};
    out.status = ChangeOutcome::Status::kRetryLater;
    out.reason = "retry later: " + reason;
  }
}

}  // namespace

std::vector<ChangeOutcome> EtcdStore::commit(const std::vector<ChangeRequest>& requests) {
  std::vector<ChangeOutcome> outcomes;
  outcomes.reserve(requests.size());
  if (options_.read_only) {
    std::vector<ChangeOutcome> refused(requests.size());
    retry_later(refused, "the etcd store is open read-only");
    return refused;
  }
  // Groups that each fit one Txn; revisions stay contiguous across them.
  for (std::size_t first = 0; first < requests.size(); first += options_.max_requests_per_txn) {
    const auto last = std::min(requests.size(), first + options_.max_requests_per_txn);
    const std::vector<ChangeRequest> group(requests.begin() + static_cast<std::ptrdiff_t>(first),
                                           requests.begin() + static_cast<std::ptrdiff_t>(last));
    auto answered = commit_group(group);
    outcomes.insert(outcomes.end(), std::make_move_iterator(answered.begin()),
                    std::make_move_iterator(answered.end()));
  }
  return outcomes;
}

std::vector<ChangeOutcome> EtcdStore::commit_group(const std::vector<ChangeRequest>& requests) {
  std::string why;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    std::vector<ChangeOutcome> outcomes(requests.size());
    Attempt a = Attempt::kGiveUp;
    try {
      a = try_group(requests, outcomes, why);
    } catch (const std::exception& e) {
      why = std::string("storage error: ") + e.what();
    }
    if (a == Attempt::kDone) return outcomes;
    if (a == Attempt::kTooLarge && requests.size() > 1) {
      // Split in halves; each half is a group of its own.
      const auto half = requests.size() / 2;
      auto front =
          commit_group({requests.begin(), requests.begin() + static_cast<std::ptrdiff_t>(half)});
      auto back =
          commit_group({requests.begin() + static_cast<std::ptrdiff_t>(half), requests.end()});
      front.insert(front.end(), std::make_move_iterator(back.begin()),
                   std::make_move_iterator(back.end()));
      return front;
    }
    if (a != Attempt::kRetry) break;
  }
  std::vector<ChangeOutcome> outcomes(requests.size());
  retry_later(outcomes, why.empty() ? "the etcd head kept moving" : why);
  return outcomes;
}

namespace {

// What a failed compare's failure branch told: the head, and the records of the
// group's requests that exist already.
struct Told {
  std::optional<etcd::KeyValue> head;
  std::vector<StoredRequest> records;
};

Told read_failure(const etcd::TxnResult& txn) {
  Told told;
  for (std::size_t i = 0; i < txn.gets.size(); ++i) {
    if (txn.gets[i].empty()) continue;
    if (i == 0) {
      told.head = txn.gets[i].front();
    } else if (auto r = etcd_codec::decode_request(txn.gets[i].front().value); r) {
      told.records.push_back(std::move(r).value());
    }
  }
  return told;
}

}  // namespace

EtcdStore::Attempt EtcdStore::after_foreign_head(std::string& why) {
  auto moved = refresh();
  if (!moved) {
    why = "following the head: " + moved.error().message;
    return Attempt::kGiveUp;
  }
  return Attempt::kRetry;
}

std::optional<EtcdStore::Attempt> EtcdStore::plan_batch(Batch& batch,
                                                        const std::vector<ChangeRequest>& requests,
                                                        std::vector<ChangeOutcome>& outcomes,
                                                        std::string& why) {
  if (auto finished = finish_pending(); !finished) {
    why = finished.error().message;
    return Attempt::kGiveUp;
  }
  batch.head = head_;
  batch.nonce = ++nonce_seed_;
  try {
    plan(batch, requests, outcomes);
  } catch (...) {
    undo(batch);
    throw;
  }
  if (!batch.wrote) return Attempt::kDone;
  return std::nullopt;
}

EtcdStore::Attempt EtcdStore::try_group(const std::vector<ChangeRequest>& requests,
                                        std::vector<ChangeOutcome>& outcomes, std::string& why) {
  Batch batch;
  if (auto ended = plan_batch(batch, requests, outcomes, why)) return *ended;
  TxnPlan txn;
  txn.compares.push_back(Compare{head_key(), Compare::Target::kModRevision, head_mod_});
  txn.failure.push_back(Op{Op::Kind::kGet, head_key(), {}, {}});
  for (const auto& [c, op] : batch.versions) {
    txn.put(version_key(c.revision), codec::encode_version(c, op));
    txn.put(history_key(c.id, c.version), codec::padded(c.revision));
  }
  for (const auto& r : batch.records) {
    txn.compares.push_back(Compare{request_key(r), Compare::Target::kVersion, 0});
    txn.failure.push_back(Op{Op::Kind::kGet, request_key(r), {}, {}});
    txn.put(request_key(r), codec::encode_request(r));
  }
  txn.put(head_key(), codec::encode_head(to_codec(batch.head, 0, batch.nonce)));
  if (txn.success.size() > options_.max_txn_ops || txn.bytes > options_.max_txn_bytes) {
    if (requests.size() > 1) {
      undo(batch);
      return Attempt::kTooLarge;
    }
    return commit_chunked(batch, why);
  }
  const auto result = client_->txn(txn.compares, txn.success, txn.failure);
  if (result.status == CallStatus::kOk && result.succeeded) {
    batch.committed_mod = result.header_revision;
    make_visible(batch);
    return Attempt::kDone;
  }
  if (result.status != CallStatus::kUnknown) undo(batch);
  if (result.status == CallStatus::kOk) {
    // A compare failed: another writer moved the head, or a request is a repeat.
    const auto told = read_failure(result);
    for (const auto& r : told.records) known_[request_key(r)] = r;
    if (told.head && told.head->mod_revision != head_mod_) return after_foreign_head(why);
    return Attempt::kRetry;
  }
  if (result.status == CallStatus::kNoSpace) {
    why = no_space_reason(result.message);
    return Attempt::kGiveUp;
  }
  if (result.status == CallStatus::kFailed) {
    why = "etcd refused the commit: " + result.message;
    return Attempt::kGiveUp;
  }
  // Unknown: read the head back before anything is answered or retried.
  auto head = read_head_until_known();
  if (head) {
    auto decoded = codec::decode_head(head.value().value);
    if (decoded && decoded.value().writer_nonce == batch.nonce &&
        decoded.value().revision == batch.head.revision) {
      batch.committed_mod = head.value().mod_revision;  // ours landed
      make_visible(batch);
      return Attempt::kDone;
    }
  }
  undo(batch);
  if (!head) {
    why =
        "the outcome of a commit is unknown (" + result.message + "), and " + head.error().message;
    return Attempt::kGiveUp;
  }
  if (head.value().mod_revision == head_mod_) return Attempt::kRetry;  // not applied
  return after_foreign_head(why);
}

// The whole batch as one change: planned at once, staged in chunks, visible in one
// final head Txn (an import of any size; docs/store.md, "One change of any size").
std::vector<ChangeOutcome> EtcdStore::commit_as_one(const std::vector<ChangeRequest>& requests) {
  if (options_.read_only || requests.size() <= options_.max_requests_per_txn) {
    return commit(requests);
  }
  std::string why;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    std::vector<ChangeOutcome> outcomes(requests.size());
    Attempt a = Attempt::kGiveUp;
    try {
      a = try_as_one(requests, outcomes, why);
    } catch (const std::exception& e) {
      why = std::string("storage error: ") + e.what();
    }
    if (a == Attempt::kDone) return outcomes;
    if (a != Attempt::kRetry) break;
  }
  std::vector<ChangeOutcome> outcomes(requests.size());
  retry_later(outcomes, why.empty() ? "the etcd head kept moving" : why);
  return outcomes;
}

EtcdStore::Attempt EtcdStore::try_as_one(const std::vector<ChangeRequest>& requests,
                                         std::vector<ChangeOutcome>& outcomes, std::string& why) {
  Batch batch;
  if (auto ended = plan_batch(batch, requests, outcomes, why)) return *ended;
  return commit_chunked(batch, why);
}

EtcdStore::Attempt EtcdStore::commit_chunked(Batch& batch, std::string& why) {
  const auto a = write_chunked(batch, why);
  if (a != Attempt::kDone) {
    undo(batch);
    return a;
  }
  make_visible(batch);
  // Committed whatever happens next: a failed copy is finished by the next commit.
  (void)finish_pending();
  return Attempt::kDone;
}

std::string EtcdStore::staging_prefix(std::uint64_t nonce) const {
  return options_.prefix + "s/" + codec::padded(nonce) + "/";
}

// The request records of a chunked commit, staged under s/<nonce>/ in chunks that
// compare on the claimed head and on each record's q/ key not existing (a repeat found
// here is learnt, and the batch is planned again).
EtcdStore::Attempt EtcdStore::stage_records(const Batch& batch, std::int64_t claim_mod,
                                            std::string& why) {
  const auto per_txn = options_.max_requests_per_txn;
  for (std::size_t first = 0; first < batch.records.size(); first += per_txn) {
    const auto last = std::min(batch.records.size(), first + per_txn);
    std::vector<Compare> compares{Compare{head_key(), Compare::Target::kModRevision, claim_mod}};
    std::vector<Op> puts;
    std::vector<Op> gets{Op{Op::Kind::kGet, head_key(), {}, {}}};
    for (std::size_t i = first; i < last; ++i) {
      const auto& r = batch.records[i];
      compares.push_back(Compare{request_key(r), Compare::Target::kVersion, 0});
      puts.push_back(Op{Op::Kind::kPut,
                        staging_prefix(batch.nonce) + codec::padded(i, 10),
                        codec::encode_request(r),
                        {}});
      gets.push_back(Op{Op::Kind::kGet, request_key(r), {}, {}});
    }
    bool sent = false;
    for (int attempt = 0; attempt < kMaxAttempts && !sent; ++attempt) {
      const auto r = client_->txn(compares, puts, gets);
      if (r.status == CallStatus::kOk && r.succeeded) {
        sent = true;
      } else if (r.status == CallStatus::kOk) {
        const auto told = read_failure(r);
        for (const auto& known : told.records) known_[request_key(known)] = known;
        if (told.head && told.head->mod_revision != claim_mod) {
          why = "another writer took the head over during a chunked commit";
          return Attempt::kGiveUp;
        }
        return Attempt::kRetry;  // a repeat: planned again, answered as a duplicate
      } else if (r.status != CallStatus::kUnknown) {
        why = r.status == CallStatus::kNoSpace ? no_space_reason(r.message) : r.message;
        return Attempt::kGiveUp;
      } else if (auto head = read_head_until_known();
                 !head || head.value().mod_revision != claim_mod) {
        why = "a chunk's outcome is unknown and the head moved";
        return Attempt::kGiveUp;
      }
    }
    if (!sent) {
      why = "a chunk kept failing";
      return Attempt::kGiveUp;
    }
  }
  return Attempt::kDone;
}

// Copies the staged request records of a visible commit to their q/ keys and clears
// the head's pending mark. Any writer may do it, several at once: the copies are the
// same records, and no commit goes on a head that still has records pending.
Result<void> EtcdStore::finish_pending() {
  const auto nonce = head_.pending_nonce;
  if (nonce == 0) return ok_result();
  const auto where = "etcd " + location() + ": copying the request records of a large commit: ";
  const auto prefix = staging_prefix(nonce);
  std::string next = prefix;
  std::vector<Op> chunk;
  auto send = [&]() -> Result<void> {
    for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
      const auto r = client_->txn({}, chunk);
      if (r.status == CallStatus::kOk) {
        chunk.clear();
        return ok_result();
      }
      if (r.status != CallStatus::kUnknown) {
        return Error{where +
                     (r.status == CallStatus::kNoSpace ? no_space_reason(r.message) : r.message)};
      }
    }
    return Error{where + "no answer"};
  };
  while (true) {
    auto page = client_->range(next, etcd::prefix_end(prefix), kPage);
    if (page.status != CallStatus::kOk) return Error{where + page.message};
    for (const auto& kv : page.kvs) {
      auto r = codec::decode_request(kv.value);
      if (!r) return Error{where + kv.key + ": " + r.error().message};
      chunk.push_back(Op{Op::Kind::kPut, request_key(r.value()), kv.value, {}});
      if (chunk.size() >= options_.max_txn_ops) {
        if (auto sent = send(); !sent) return sent;
      }
    }
    if (!page.more || page.kvs.empty()) break;
    next = page.kvs.back().key + '\0';
  }
  if (!chunk.empty()) {
    if (auto sent = send(); !sent) return sent;
  }
  HeadState cleared = head_;
  cleared.pending_nonce = 0;
  const auto r = client_->txn(
      {Compare{head_key(), Compare::Target::kModRevision, head_mod_}},
      {Op{Op::Kind::kPut, head_key(), codec::encode_head(to_codec(cleared, 0, ++nonce_seed_)), {}},
       Op{Op::Kind::kDeleteRange, prefix, {}, etcd::prefix_end(prefix)}});
  if (r.status == CallStatus::kOk && r.succeeded) {
    head_ = cleared;
    head_mod_ = r.header_revision;
    return ok_result();
  }
  // Another writer cleared it (or moved on), or the outcome is unknown: read the head.
  if (auto moved = refresh(); !moved) return Error{where + moved.error().message};
  if (head_.pending_nonce == nonce) return Error{where + "the head still has them pending"};
  return ok_result();
}

// A change too large for one Txn: claim the head (visible state unchanged), write the
// versions in chunks that each compare on the claimed head, then the final head Txn
// with the request record. Another writer overwriting the head fences every later
// chunk; staged keys above the head's revision are never read (and are overwritten).
EtcdStore::Attempt EtcdStore::write_chunked(Batch& batch, std::string& why) {
  std::int64_t claim_mod = 0;
  if (const auto a = claim_head(batch, claim_mod, why); a != Attempt::kDone) return a;
  if (!write_chunks(batch, claim_mod, why)) return Attempt::kGiveUp;
  if (const auto a = stage_records(batch, claim_mod, why); a != Attempt::kDone) return a;
  return write_final_head(batch, claim_mod, why);
}

EtcdStore::Attempt EtcdStore::claim_head(const Batch& batch, std::int64_t& claim_mod,
                                         std::string& why) {
  const std::uint64_t claim = batch.nonce;
  const auto claimed_head = codec::encode_head(to_codec(head_, claim, 0));
  // What abandoned claims staged goes: versions above the head, and every staged
  // request record (none is pending: a head with pending records is finished first).
  const auto staging = options_.prefix + "s/";
  auto claimed = client_->txn({Compare{head_key(), Compare::Target::kModRevision, head_mod_}},
                              {Op{Op::Kind::kPut, head_key(), claimed_head, {}},
                               Op{Op::Kind::kDeleteRange,
                                  version_key(head_.revision + 1),
                                  {},
                                  etcd::prefix_end(options_.prefix + "v/")},
                               Op{Op::Kind::kDeleteRange, staging, {}, etcd::prefix_end(staging)}},
                              {Op{Op::Kind::kGet, head_key(), {}, {}}});
  if (claimed.status == CallStatus::kOk && claimed.succeeded) {
    claim_mod = claimed.header_revision;
  } else if (claimed.status == CallStatus::kOk) {
    const auto told = read_failure(claimed);
    for (const auto& r : told.records) known_[request_key(r)] = r;
    if (told.head && told.head->mod_revision != head_mod_) return after_foreign_head(why);
    return Attempt::kRetry;
  } else if (claimed.status == CallStatus::kNoSpace || claimed.status == CallStatus::kFailed) {
    why = claimed.status == CallStatus::kNoSpace ? no_space_reason(claimed.message)
                                                 : "etcd refused the claim: " + claimed.message;
    return Attempt::kGiveUp;
  } else {
    auto head = read_head_until_known();
    if (!head) {
      why = "the outcome of a claim is unknown: " + head.error().message;
      return Attempt::kGiveUp;
    }
    auto decoded = codec::decode_head(head.value().value);
    if (!(decoded && decoded.value().claim == claim)) {
      if (head.value().mod_revision == head_mod_) return Attempt::kRetry;
      return after_foreign_head(why);
    }
    claim_mod = head.value().mod_revision;
  }
  return Attempt::kDone;
}

bool EtcdStore::write_chunks(const Batch& batch, std::int64_t claim_mod, std::string& why) {
  // The chunks: every one compares on the claimed head.
  std::vector<Op> chunk;
  std::size_t bytes = 0;
  auto send = [&]() -> bool {
    for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
      auto r = client_->txn({Compare{head_key(), Compare::Target::kModRevision, claim_mod}}, chunk);
      if (r.status == CallStatus::kOk) {
        if (!r.succeeded) why = "another writer took the head over during a chunked commit";
        return r.succeeded;
      }
      if (r.status != CallStatus::kUnknown) {
        why = r.status == CallStatus::kNoSpace ? no_space_reason(r.message) : r.message;
        return false;
      }
      auto head = read_head_until_known();
      if (!head || head.value().mod_revision != claim_mod) {
        why = "a chunk's outcome is unknown and the head moved";
        return false;
      }
    }
    why = "a chunk kept failing";
    return false;
  };
  for (const auto& [c, op] : batch.versions) {
    for (auto& [k, v] : {std::pair{version_key(c.revision), codec::encode_version(c, op)},
                         std::pair{history_key(c.id, c.version), codec::padded(c.revision)}}) {
      bytes += k.size() + v.size() + 16;
      chunk.push_back(Op{Op::Kind::kPut, k, v, {}});
    }
    if (chunk.size() + 2 > options_.max_txn_ops || bytes > options_.max_txn_bytes) {
      if (!send()) return false;
      chunk.clear();
      bytes = 0;
    }
  }
  return chunk.empty() || send();
}

EtcdStore::Attempt EtcdStore::write_final_head(Batch& batch, std::int64_t claim_mod,
                                               std::string& why) {
  // The final head Txn: the change becomes visible at once, its request records staged
  // (pending) until finish_pending() copies them.
  batch.head.pending_nonce = batch.nonce;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    auto r = client_->txn({Compare{head_key(), Compare::Target::kModRevision, claim_mod}},
                          {Op{Op::Kind::kPut,
                              head_key(),
                              codec::encode_head(to_codec(batch.head, 0, batch.nonce)),
                              {}}});
    if (r.status == CallStatus::kOk) {
      if (!r.succeeded) {
        why = "another writer took the head over before the final Txn";
        return Attempt::kGiveUp;
      }
      batch.committed_mod = r.header_revision;
      return Attempt::kDone;
    }
    if (r.status != CallStatus::kUnknown) {
      why = r.status == CallStatus::kNoSpace ? no_space_reason(r.message) : r.message;
      return Attempt::kGiveUp;
    }
    auto head = read_head_until_known();
    if (!head) {
      why = "the final Txn's outcome is unknown: " + head.error().message;
      return Attempt::kGiveUp;
    }
    auto decoded = codec::decode_head(head.value().value);
    if (decoded && decoded.value().writer_nonce == batch.nonce) {
      batch.committed_mod = head.value().mod_revision;
      return Attempt::kDone;
    }
    if (head.value().mod_revision != claim_mod) {
      why = "another writer took the head over before the final Txn";
      return Attempt::kGiveUp;
    }
  }
  why = "the final head Txn kept failing";
  return Attempt::kGiveUp;
}

// ------------------------------------------------------------ reads

void EtcdStore::each_newest_after(std::uint64_t after_revision,
                                  const std::function<void(const core::Correction&)>& visit,
                                  std::size_t limit) const {
  std::vector<const core::Correction*> changed;
  for (const auto& c : newest_) {
    if (c.revision > after_revision) changed.push_back(&c);
  }
  std::sort(changed.begin(), changed.end(),
            [](const auto* a, const auto* b) { return a->revision < b->revision; });
  std::size_t visited = 0;
  for (const auto* c : changed) {
    if (limit != 0 && visited >= limit) break;
    visit(*c);
    ++visited;
  }
}

std::vector<core::Correction> EtcdStore::newest_after(std::uint64_t after_revision,
                                                      std::size_t limit) const {
  std::vector<core::Correction> out;
  each_newest_after(
      after_revision, [&](const core::Correction& c) { out.push_back(c); }, limit);
  return out;
}

Result<std::vector<core::Correction>> EtcdStore::live_at(std::optional<std::uint64_t> revision,
                                                         std::size_t limit) const {
  std::vector<core::Correction> out;
  if (!revision || *revision >= head_.revision) {
    for (const auto& c : newest_) {
      if (limit != 0 && out.size() >= limit) break;
      if (c.revision != 0 && c.live) out.push_back(c);
    }
    return out;
  }
  auto log = read_log(1, *revision);
  if (!log) return log.error();
  std::map<std::uint64_t, core::Correction> then;
  for (auto& v : log.value()) then[v.correction.id] = std::move(v.correction);
  for (auto& [id, c] : then) {
    if (limit != 0 && out.size() >= limit) break;
    if (c.live) out.push_back(std::move(c));
  }
  return out;
}

Result<std::vector<std::pair<std::uint64_t, std::uint64_t>>> EtcdStore::live_conflict_pairs(
    const std::vector<std::uint64_t>& ids) const {
  if (ids.empty())
    return std::vector<std::pair<std::uint64_t, std::uint64_t>>(pairs_.begin(), pairs_.end());
  const std::set<std::uint64_t> wanted(ids.begin(), ids.end());
  std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
  for (const auto& p : pairs_) {
    if (wanted.count(p.first) != 0 || wanted.count(p.second) != 0) out.push_back(p);
  }
  return out;
}

Result<std::vector<core::Correction>> EtcdStore::history(std::uint64_t id) const {
  const auto prefix = key("c/", id) + "/";
  auto index = client_->range(prefix, etcd::prefix_end(prefix));
  if (index.status != CallStatus::kOk) return Error{index.message};
  std::vector<core::Correction> out;
  std::vector<Op> gets;
  auto fetch = [&]() -> Result<void> {
    auto r = client_->txn({}, gets);
    if (r.status != CallStatus::kOk) return Error{r.message};
    for (const auto& kvs : r.gets) {
      if (kvs.empty()) continue;
      auto v = codec::decode_version(kvs.front().value, options_.decision);
      if (!v) return Error{kvs.front().key + ": " + v.error().message};
      // A key staged by a writer that never committed is not history.
      if (v.value().correction.id == id && v.value().correction.revision <= head_.revision) {
        out.push_back(std::move(v).value().correction);
      }
    }
    gets.clear();
    return ok_result();
  };
  for (const auto& kv : index.kvs) {
    const auto revision = std::stoull(kv.value);
    if (revision > head_.revision) continue;
    gets.push_back(Op{Op::Kind::kGet, version_key(revision), {}, {}});
    if (gets.size() == 100) {
      if (auto f = fetch(); !f) return f.error();
    }
  }
  if (!gets.empty()) {
    if (auto f = fetch(); !f) return f.error();
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.version < b.version; });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const auto& a, const auto& b) { return a.version == b.version; }),
            out.end());
  if (out.empty()) return Error{"no correction " + std::to_string(id)};
  return out;
}

Result<std::vector<DiffEntry>> EtcdStore::diff(std::uint64_t from, std::uint64_t to) const {
  if (from > head_.revision || to > head_.revision) {
    return Error{"revision out of range: the store is at revision " +
                 std::to_string(head_.revision)};
  }
  auto before = live_at(from);
  if (!before) return before.error();
  auto after = live_at(to);
  if (!after) return after.error();
  std::map<std::uint64_t, DiffEntry> entries;
  for (auto& c : before.value()) entries[c.id].before = c;
  for (auto& c : after.value()) entries[c.id].after = c;
  std::vector<DiffEntry> out;
  for (auto& [id, e] : entries) {
    e.id = id;
    if (e.before && e.after && e.before->version == e.after->version) continue;
    if (e.before && e.after && e.before->choice == e.after->choice) continue;
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<std::pair<std::uint64_t, std::uint64_t>> EtcdStore::conflict_pairs(
    const std::vector<core::Correction>& corrections) const {
  ConflictIndex index(options_.decision);
  for (const auto& c : corrections) {
    if (c.live) index.upsert(c);
  }
  std::set<std::pair<std::uint64_t, std::uint64_t>> pairs;
  for (const auto& c : corrections) {
    if (!c.live) continue;
    for (auto other : index.conflicts(c.point, c.state, c.choice, c.id)) {
      pairs.insert({std::min(c.id, other), std::max(c.id, other)});
    }
  }
  return {pairs.begin(), pairs.end()};
}

std::vector<etcd::MemberStatus> EtcdStore::members() const { return client_->status(); }

StoreStats EtcdStore::stats() const {
  StoreStats s;
  s.revision = head_.revision;
  s.corrections = head_.counters.corrections;
  s.live_action = head_.counters.live_action;
  s.live_dribble = head_.counters.live_dribble;
  s.live = s.live_action + s.live_dribble;
  s.retracted = s.corrections - s.live;
  s.requests = head_.counters.requests;
  s.conflict_pairs = head_.counters.conflict_pairs;
  s.schema_version = kSchemaVersion;
  s.store_id = head_.store_id;
  s.store_uuid = head_.store_uuid;
  for (const auto& m : client_->status()) {
    if (m.answered) {
      s.file_bytes = static_cast<std::uint64_t>(m.db_size);
      break;
    }
  }
  return s;
}

void EtcdStore::each_version(std::uint64_t after_revision,
                             const std::function<void(const StoredVersion&)>& visit) const {
  for (std::uint64_t from = after_revision + 1; from <= head_.revision; from += kPage) {
    auto log = read_log(from, std::min<std::uint64_t>(head_.revision, from + kPage - 1));
    if (!log) throw std::runtime_error(log.error().message);
    for (const auto& v : log.value()) visit(v);
  }
}

void EtcdStore::each_request(const std::function<void(const StoredRequest&)>& visit) const {
  const auto prefix = options_.prefix + "q/";
  std::string next = prefix;
  const auto end = etcd::prefix_end(prefix);
  std::vector<StoredRequest> all;
  while (true) {
    auto r = client_->range(next, end, kPage);
    if (r.status != CallStatus::kOk) throw std::runtime_error(r.message);
    for (const auto& kv : r.kvs) {
      auto q = codec::decode_request(kv.value);
      if (!q) throw std::runtime_error(kv.key + ": " + q.error().message);
      all.push_back(std::move(q).value());
    }
    if (!r.more || r.kvs.empty()) break;
    next = r.kvs.back().key + '\0';
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
    return std::tie(a.revision, a.incarnation, a.client_id, a.request_id) <
           std::tie(b.revision, b.incarnation, b.client_id, b.request_id);
  });
  for (const auto& q : all) visit(q);
}

std::vector<std::string> EtcdStore::check() const {
  std::vector<std::string> problems;
  try {
    std::map<std::uint64_t, std::uint32_t> versions;  // id -> highest version seen
    std::map<std::pair<std::uint64_t, std::uint32_t>, std::uint64_t> revision_of;
    std::vector<core::Correction> live;
    std::map<std::uint64_t, core::Correction> newest;
    std::uint64_t expected = 1;
    each_version(0, [&](const StoredVersion& v) {
      const auto& c = v.correction;
      if (c.revision != expected) {
        problems.push_back("revisions are not contiguous: " + std::to_string(c.revision) +
                           " where " + std::to_string(expected) + " was expected");
      }
      expected = c.revision + 1;
      auto& seen = versions[c.id];
      if (c.version != seen + 1) {
        problems.push_back("correction " + std::to_string(c.id) + ": version " +
                           std::to_string(c.version) + " follows " + std::to_string(seen));
      }
      seen = c.version;
      revision_of[{c.id, c.version}] = c.revision;
      newest[c.id] = c;
    });
    if (expected != head_.revision + 1) {
      problems.push_back("the log ends at revision " + std::to_string(expected - 1) +
                         ", the head says " + std::to_string(head_.revision));
    }
    // The history index: every version has its key, pointing at its revision.
    const auto cprefix = options_.prefix + "c/";
    std::size_t indexed = 0;
    std::string next = cprefix;
    while (true) {
      auto r = client_->range(next, etcd::prefix_end(cprefix), kPage);
      if (r.status != CallStatus::kOk) throw std::runtime_error(r.message);
      for (const auto& kv : r.kvs) {
        const auto rest = kv.key.substr(cprefix.size());
        const auto id = std::stoull(rest.substr(0, rest.find('/')));
        const auto version = static_cast<std::uint32_t>(trailing_number(kv.key));
        const auto revision = std::stoull(kv.value);
        if (revision > head_.revision) continue;  // staged by a writer that never committed
        const auto it = revision_of.find({id, version});
        if (it == revision_of.end() || it->second != revision) {
          problems.push_back(kv.key + " points at revision " + kv.value +
                             ", which is not that version");
        } else {
          ++indexed;
        }
      }
      if (!r.more || r.kvs.empty()) break;
      next = r.kvs.back().key + '\0';
    }
    if (indexed != revision_of.size()) {
      problems.push_back(std::to_string(revision_of.size() - indexed) +
                         " versions have no history key");
    }
    std::uint64_t requests = 0;
    each_request([&](const StoredRequest& q) {
      ++requests;
      if (q.revision == 0 || q.revision > head_.revision) {
        problems.push_back("request " + std::to_string(q.incarnation) + "/" +
                           std::to_string(q.request_id) + " points at a missing revision " +
                           std::to_string(q.revision));
      }
    });
    if (head_.pending_nonce != 0) {
      // A large commit whose request records are still staged (their writer stopped
      // before copying them; the next commit copies them): counted where they are.
      const auto staged = staging_prefix(head_.pending_nonce);
      auto keys = client_->range(staged, etcd::prefix_end(staged), 0, true);
      if (keys.status != CallStatus::kOk) throw std::runtime_error(keys.message);
      requests += keys.kvs.size();
    }
    StoreCounters rows;
    rows.corrections = newest.size();
    rows.requests = requests;
    for (const auto& [id, c] : newest) {
      if (!c.live) continue;
      (c.point == core::DecisionPoint::kAction ? rows.live_action : rows.live_dribble) += 1;
      live.push_back(c);
    }
    rows.conflict_pairs = conflict_pairs(live).size();
    auto head = client_->range(head_key());
    if (head.status != CallStatus::kOk || head.kvs.empty()) {
      problems.push_back("cannot read the head: " + head.message);
    } else if (auto h = codec::decode_head(head.kvs.front().value); !h) {
      problems.push_back(head_key() + ": " + h.error().message);
    } else if (!(h.value().counters == rows) || h.value().revision != head_.revision) {
      const auto& n = h.value().counters;
      problems.push_back(
          "the counters in the head (" + std::to_string(n.corrections) + " corrections, " +
          std::to_string(n.live_action) + "+" + std::to_string(n.live_dribble) + " live, " +
          std::to_string(n.requests) + " requests, " + std::to_string(n.conflict_pairs) +
          " conflict pairs, revision " + std::to_string(h.value().revision) +
          ") disagree with the keys (" + std::to_string(rows.corrections) + ", " +
          std::to_string(rows.live_action) + "+" + std::to_string(rows.live_dribble) + ", " +
          std::to_string(rows.requests) + ", " + std::to_string(rows.conflict_pairs) +
          ", revision " + std::to_string(head_.revision) + ")");
    }
  } catch (const std::exception& e) {
    problems.push_back(e.what());
  }
  return problems;
}

Result<void> EtcdStore::checkpoint(std::chrono::milliseconds /*busy_wait*/) {
  return ok_result();  // every commit is already on a quorum's disks
}

Result<void> EtcdStore::probe_writable() {
  if (options_.read_only) return Error{"etcd " + location() + " is open read-only"};
  // A real write outside the store's keys: refused as a commit would be (no space,
  // no quorum, no permission).
  auto r = client_->txn(
      {}, {Op{Op::Kind::kPut, options_.prefix + "probe", std::to_string(now_ns()), {}}});
  if (r.status == CallStatus::kOk) return ok_result();
  if (r.status == CallStatus::kNoSpace) return Error{no_space_reason(r.message)};
  return Error{"etcd: " + r.message};
}

Result<void> EtcdStore::append_migrated(const std::vector<StoredVersion>& versions,
                                        const std::vector<StoredRequest>& requests,
                                        std::uint32_t store_id, std::uint64_t store_uuid) {
  if (head_.revision != 0) {
    return Error{"etcd " + location() + " already holds revision " +
                 std::to_string(head_.revision) + "; migrate into an empty prefix"};
  }
  // The final head, from the versions as the log would give it.
  EtcdStore scratch(options_);
  scratch.client_ = nullptr;
  for (const auto& v : versions) {
    const auto& c = v.correction;
    if (c.revision != scratch.head_.revision + 1) {
      return Error{"migrate: revision " + std::to_string(c.revision) + " after " +
                   std::to_string(scratch.head_.revision)};
    }
    auto& n = scratch.head_.counters;
    const bool known = c.id <= scratch.newest_.size() && scratch.newest_[c.id - 1].revision != 0;
    if (!known) ++n.corrections;
    if (known && scratch.newest_[c.id - 1].live) {
      (scratch.newest_[c.id - 1].point == core::DecisionPoint::kAction ? n.live_action
                                                                       : n.live_dribble) -= 1;
    }
    if (c.live) (c.point == core::DecisionPoint::kAction ? n.live_action : n.live_dribble) += 1;
    scratch.apply_committed(c);
    scratch.head_.revision = c.revision;
    scratch.head_.next_id = std::max(scratch.head_.next_id, c.id + 1);
  }
  HeadState final_head = scratch.head_;
  final_head.counters.conflict_pairs = scratch.pairs_.size();
  final_head.counters.requests = requests.size();
  final_head.store_id = store_id;
  final_head.store_uuid = store_uuid;
  final_head.created_ns = head_.created_ns;
  // Claim, chunks, final head: as a chunked commit, with our own records.
  const std::uint64_t claim = ++nonce_seed_;
  auto claimed = client_->txn(
      {Compare{head_key(), Compare::Target::kModRevision, head_mod_}},
      {Op{Op::Kind::kPut, head_key(), codec::encode_head(to_codec(head_, claim, 0)), {}}});
  if (claimed.status != CallStatus::kOk || !claimed.succeeded) {
    return Error{
        "migrate: could not claim the head: " +
        (claimed.message.empty() ? std::string("another writer moved it") : claimed.message)};
  }
  const auto claim_mod = claimed.header_revision;
  std::vector<Op> chunk;
  std::size_t bytes = 0;
  auto send = [&]() -> Result<void> {
    auto r = client_->txn({Compare{head_key(), Compare::Target::kModRevision, claim_mod}}, chunk);
    chunk.clear();
    bytes = 0;
    if (r.status == CallStatus::kNoSpace) return Error{no_space_reason(r.message)};
    if (r.status != CallStatus::kOk) return Error{"migrate: " + r.message};
    if (!r.succeeded) return Error{"migrate: another writer took the head over"};
    return ok_result();
  };
  auto add = [&](std::string k, std::string v) -> Result<void> {
    bytes += k.size() + v.size() + 16;
    chunk.push_back(Op{Op::Kind::kPut, std::move(k), std::move(v), {}});
    if (chunk.size() + 1 >= options_.max_txn_ops || bytes > options_.max_txn_bytes) return send();
    return ok_result();
  };
  for (const auto& v : versions) {
    const auto& c = v.correction;
    if (auto a = add(version_key(c.revision), codec::encode_version(c, v.op)); !a) return a;
    if (auto a = add(history_key(c.id, c.version), codec::padded(c.revision)); !a) return a;
  }
  for (const auto& q : requests) {
    if (auto a = add(request_key(q), codec::encode_request(q)); !a) return a;
  }
  if (!chunk.empty()) {
    if (auto s = send(); !s) return s;
  }
  auto done = client_->txn(
      {Compare{head_key(), Compare::Target::kModRevision, claim_mod}},
      {Op{Op::Kind::kPut, head_key(), codec::encode_head(to_codec(final_head, 0, claim)), {}}});
  if (done.status != CallStatus::kOk || !done.succeeded) {
    return Error{"migrate: the final head Txn failed: " + done.message};
  }
  head_ = HeadState{};
  head_.store_id = final_head.store_id;
  head_.store_uuid = final_head.store_uuid;
  head_.created_ns = final_head.created_ns;
  head_.counters.requests = final_head.counters.requests;
  head_mod_ = done.header_revision;
  newest_.clear();
  pairs_.clear();
  index_ = ConflictIndex(options_.decision);
  return follow(final_head.revision);
}

}  // namespace cdemo::store
