#pragma once

// Admission control for the store's request queue: what one DDS writer may hold
// and how fast it may ask. No DDS header here; the service turns a sample's
// publication handle into a WriterId.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace cdemo::store_service {

// The GUID of the DataWriter a sample came from (SampleInfo::publication_handle).
using WriterId = std::array<std::uint8_t, 16>;

// "01.0f.ab…" short form for logs: the participant prefix and the entity id.
[[nodiscard]] std::string to_string(const WriterId& id);

// Per-writer limits. A well-behaved robot submits a few corrections a minute; a
// bulk import or a benchmark a few thousand a second. The defaults leave both far
// below the limits and stop a flooding or broken peer well before it starves the
// others or grows the store's memory.
struct AdmissionOptions {
  double submissions_per_s = 5000;  // sustained rate per writer
  double submission_burst = 10000;  // token bucket depth per writer
  double catch_ups_per_s = 5;       // a catch-up can send the whole store
  double catch_up_burst = 10;
  std::size_t queued_per_writer = 4096;  // waiting items per writer
  std::size_t queued_total = 65536;      // waiting items, all writers
  std::size_t max_writers = 4096;        // writers tracked at once; idle ones are forgotten
  double refusal_replies_per_s = 20;     // refusals answered per writer; the rest dropped
  void validate() const;                 // throws std::invalid_argument naming the field
};

enum class RequestKind { kSubmission, kCatchUp };

// Why a request was not queued; kQueued if it was.
enum class Admission { kQueued, kOverRate, kOverWriterQuota, kQueueFull, kTooManyWriters };

[[nodiscard]] const char* describe(Admission admission);

struct AdmissionVerdict {
  Admission admission = Admission::kQueued;
  // For a refusal: whether to answer it. Refusals are answered at a bounded rate
  // per writer, so a flood costs the store at most that many replies.
  bool answer = false;
};

// A token bucket: `rate` tokens a second, at most `depth` saved up.
class TokenBucket {
 public:
  TokenBucket(double rate, double depth, std::chrono::steady_clock::time_point now);
  [[nodiscard]] bool take(std::chrono::steady_clock::time_point now);
  // True when the bucket is full again: the writer has been quiet long enough to forget.
  [[nodiscard]] bool full(std::chrono::steady_clock::time_point now) const;

 private:
  void refill(std::chrono::steady_clock::time_point now);
  double rate_;
  double depth_;
  double tokens_;
  std::chrono::steady_clock::time_point last_;
};

// The request queue of the store: one FIFO per writer, drained round robin, so a
// writer with thousands waiting delays another writer by at most one item per
// round. Not thread-safe: the service holds its own mutex around it.
template <typename Item>
class FairQueue {
 public:
  explicit FairQueue(AdmissionOptions options) : options_(options) { options_.validate(); }

  AdmissionVerdict push(const WriterId& writer, RequestKind kind, Item item,
                        std::chrono::steady_clock::time_point now) {
    return push_made(
        writer, kind, [&] { return std::move(item); }, now);
  }

  // As push, but the item is made (by `make()`) only once it is admitted: a refused
  // request of a flood then costs a map lookup, not a conversion.
  template <typename MakeItem>
  AdmissionVerdict push_made(const WriterId& writer, RequestKind kind, MakeItem&& make,
                             std::chrono::steady_clock::time_point now) {
    auto* state = find_or_add(writer, now);
    if (state == nullptr) return refuse(nullptr, Admission::kTooManyWriters, now);
    auto& bucket = kind == RequestKind::kCatchUp ? state->catch_ups : state->submissions;
    if (!bucket.take(now)) return refuse(state, Admission::kOverRate, now);
    if (state->items.size() >= options_.queued_per_writer) {
      return refuse(state, Admission::kOverWriterQuota, now);
    }
    if (size_ >= options_.queued_total) return refuse(state, Admission::kQueueFull, now);
    if (state->items.empty()) ready_.push_back(writer);
    state->items.push_back(make());
    ++size_;
    return {};
  }

  // Up to `max` items, one per writer per round.
  [[nodiscard]] std::vector<Item> pop_batch(std::size_t max) {
    std::vector<Item> out;
    while (out.size() < max && !ready_.empty()) {
      const WriterId writer = ready_.front();
      ready_.pop_front();
      auto& state = writers_.at(writer);
      out.push_back(std::move(state.items.front()));
      state.items.pop_front();
      --size_;
      if (!state.items.empty()) ready_.push_back(writer);
    }
    return out;
  }

  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t writers() const { return writers_.size(); }

 private:
  struct WriterState {
    TokenBucket submissions;
    TokenBucket catch_ups;
    TokenBucket refusal_replies;
    std::deque<Item> items;
  };

  WriterState* find_or_add(const WriterId& writer, std::chrono::steady_clock::time_point now) {
    if (auto it = writers_.find(writer); it != writers_.end()) return &it->second;
    if (writers_.size() >= options_.max_writers) forget_idle(now);
    if (writers_.size() >= options_.max_writers) return nullptr;
    auto [it, inserted] = writers_.emplace(
        writer, WriterState{TokenBucket(options_.submissions_per_s, options_.submission_burst, now),
                            TokenBucket(options_.catch_ups_per_s, options_.catch_up_burst, now),
                            TokenBucket(options_.refusal_replies_per_s,
                                        options_.refusal_replies_per_s, now),
                            {}});
    return &it->second;
  }

  // Drops writers with nothing queued whose buckets have refilled: forgetting
  // them gives them nothing they would not have had anyway.
  void forget_idle(std::chrono::steady_clock::time_point now) {
    for (auto it = writers_.begin(); it != writers_.end();) {
      const auto& s = it->second;
      const bool idle = s.items.empty() && s.submissions.full(now) && s.catch_ups.full(now);
      it = idle ? writers_.erase(it) : std::next(it);
    }
  }

  AdmissionVerdict refuse(WriterState* state, Admission why,
                          std::chrono::steady_clock::time_point now) {
    AdmissionVerdict verdict;
    verdict.admission = why;
    verdict.answer = state != nullptr && state->refusal_replies.take(now);
    return verdict;
  }

  AdmissionOptions options_;
  std::map<WriterId, WriterState> writers_;
  std::deque<WriterId> ready_;  // writers with items, in round-robin order
  std::size_t size_ = 0;
};

}  // namespace cdemo::store_service
