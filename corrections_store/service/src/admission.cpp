#include "cdemo/store_service/admission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace cdemo::store_service {
namespace {

void check_rate(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(field) + " must be a positive number");
  }
}

void check_count(std::size_t value, const char* field) {
  if (value == 0) throw std::invalid_argument(std::string(field) + " must be positive");
}

}  // namespace

std::string to_string(const WriterId& id) {
  // The participant prefix (12 bytes) names the process, the last 4 the writer in it.
  std::string out;
  char byte[4];
  for (std::size_t i = 0; i < id.size(); ++i) {
    std::snprintf(byte, sizeof(byte), "%02x", static_cast<unsigned>(id[i]));
    out += byte;
    if (i == 11)
      out += '|';
    else if (i + 1 < id.size() && i % 4 == 3)
      out += '.';
  }
  return out;
}

void AdmissionOptions::validate() const {
  check_rate(submissions_per_s, "submissions_per_s");
  check_rate(submission_burst, "submission_burst");
  check_rate(catch_ups_per_s, "catch_ups_per_s");
  check_rate(catch_up_burst, "catch_up_burst");
  check_rate(refusal_replies_per_s, "refusal_replies_per_s");
  if (submission_burst < 1.0) throw std::invalid_argument("submission_burst must be at least 1");
  if (catch_up_burst < 1.0) throw std::invalid_argument("catch_up_burst must be at least 1");
  check_count(queued_per_writer, "queued_per_writer");
  check_count(queued_total, "queued_total");
  check_count(max_writers, "max_writers");
}

const char* describe(Admission admission) {
  switch (admission) {
    case Admission::kQueued:
      return "queued";
    case Admission::kOverRate:
      return "over this writer's request rate";
    case Admission::kOverWriterQuota:
      return "too many requests of this writer waiting";
    case Admission::kQueueFull:
      return "the store's queue is full";
    case Admission::kTooManyWriters:
      return "too many writers at once";
  }
  return "unknown";
}

TokenBucket::TokenBucket(double rate, double depth, std::chrono::steady_clock::time_point now)
    : rate_(rate), depth_(depth), tokens_(depth), last_(now) {}

void TokenBucket::refill(std::chrono::steady_clock::time_point now) {
  if (now <= last_) return;
  const double seconds = std::chrono::duration<double>(now - last_).count();
  tokens_ = std::min(depth_, tokens_ + seconds * rate_);
  last_ = now;
}

bool TokenBucket::take(std::chrono::steady_clock::time_point now) {
  refill(now);
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

bool TokenBucket::full(std::chrono::steady_clock::time_point now) const {
  const double seconds = now > last_ ? std::chrono::duration<double>(now - last_).count() : 0.0;
  return tokens_ + seconds * rate_ >= depth_;
}

}  // namespace cdemo::store_service
