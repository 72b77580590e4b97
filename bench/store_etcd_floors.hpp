#pragma once
// The raw etcd floors of store_etcd_gateway_bench: what the same client library
// (cdemo::store::etcd::Client) does with the same keys and sizes as the etcd engine's
// commits, and with a range read of the engine's version keys, with no store logic,
// no DDS and no gateway behind it.
#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/store/etcd_client.hpp"

namespace cdemo::bench {

// The byte sizes of the values of the engine's keys under one prefix (docs/store.md,
// "The etcd engine"), read from a store that has commits, so that the raw Txns carry
// what the engine's do.
struct EtcdKeyShape {
  std::size_t head = 0;
  std::size_t version = 0;
  std::size_t history = 0;
  std::size_t request = 0;
};

// Throws std::runtime_error naming the key kind that `prefix` has none of.
inline EtcdKeyShape etcd_key_shape(store::etcd::Client& client, const std::string& prefix) {
  auto first_value = [&](const std::string& kind) {
    const std::string from = prefix + kind;
    const auto r =
        kind == "head" ? client.range(from) : client.range(from, store::etcd::prefix_end(from), 1);
    if (r.status != store::etcd::CallStatus::kOk || r.kvs.empty())
      throw std::runtime_error("no " + kind + " key under " + prefix + ": " + r.message);
    return r.kvs.front().value.size();
  };
  return EtcdKeyShape{first_value("head"), first_value("v/"), first_value("c/"), first_value("q/")};
}

inline std::string padded_number(std::uint64_t value, int width) {
  char text[32];
  std::snprintf(text, sizeof text, "%0*" PRIu64, width, value);
  return text;
}

// Raw Txns shaped like the engine's commit of `adds` additions: a compare on the
// head's mod_revision and one per request key (version 0), per addition a version,
// a history and a request key, then the head; on failure, gets of the head and the
// request keys. Keys are new each time, as the engine's are, under `prefix`.
class RawEtcdTxns {
 public:
  RawEtcdTxns(store::etcd::Client& client, std::string prefix, EtcdKeyShape shape)
      : client_(client), prefix_(std::move(prefix)), shape_(shape) {}

  // `txns` Txns back to back (pace 0) or `pace` apart; each one's latency (ms) is
  // appended to `latencies_ms`. Additions per second over the run (the pauses
  // excluded); throws std::runtime_error if a Txn fails.
  double run(int txns, int adds, std::vector<double>& latencies_ms,
             std::chrono::microseconds pace = std::chrono::microseconds(0)) {
    using Clock = std::chrono::steady_clock;
    double busy_s = 0;
    for (int t = 0; t < txns; ++t) {
      if (pace.count() > 0) std::this_thread::sleep_for(pace);
      std::vector<store::etcd::Compare> compares;
      std::vector<store::etcd::Op> success;
      std::vector<store::etcd::Op> failure;
      build(adds, compares, success, failure);
      const auto start = Clock::now();
      const auto r = client_.txn(compares, success, failure);
      const double s = std::chrono::duration<double>(Clock::now() - start).count();
      busy_s += s;
      latencies_ms.push_back(s * 1e3);
      if (r.status != store::etcd::CallStatus::kOk || !r.succeeded)
        throw std::runtime_error("raw etcd Txn failed: " + r.message);
      head_mod_ = r.header_revision;
    }
    return busy_s > 0 ? static_cast<double>(txns) * adds / busy_s : 0;
  }

 private:
  void build(int adds, std::vector<store::etcd::Compare>& compares,
             std::vector<store::etcd::Op>& success, std::vector<store::etcd::Op>& failure) {
    using store::etcd::Compare;
    using store::etcd::Op;
    const std::string head = prefix_ + "head";
    compares.push_back({head, Compare::Target::kModRevision, head_mod_});
    failure.push_back({Op::Kind::kGet, head, {}, {}});
    for (int i = 0; i < adds; ++i) {
      ++next_;
      const std::string request = prefix_ + "q/" + padded_number(77, 20) + "/" +
                                  padded_number(1, 10) + "/" + padded_number(next_, 20);
      compares.push_back({request, Compare::Target::kVersion, 0});
      failure.push_back({Op::Kind::kGet, request, {}, {}});
      success.push_back(
          {Op::Kind::kPut, prefix_ + "v/" + padded_number(next_, 20), value(shape_.version), {}});
      success.push_back({Op::Kind::kPut,
                         prefix_ + "c/" + padded_number(next_, 20) + "/" + padded_number(1, 10),
                         value(shape_.history),
                         {}});
      success.push_back({Op::Kind::kPut, request, value(shape_.request), {}});
    }
    success.push_back({Op::Kind::kPut, head, value(shape_.head), {}});
  }
  // Bytes that differ from one Txn to the next (as the engine's records do).
  std::string value(std::size_t size) const {
    std::string v(size, 'v');
    for (std::size_t i = 0; i < size; i += 8) v[i] = static_cast<char>('a' + (next_ + i) % 26);
    return v;
  }

  store::etcd::Client& client_;
  std::string prefix_;
  EtcdKeyShape shape_;
  std::int64_t head_mod_ = 0;  // 0: the head does not exist yet
  std::uint64_t next_ = 0;
};

// Reads the version keys <prefix>v/<revision> of revisions 1..`revisions` (the
// engine's log) in ranges of `page` revisions each, as the engine reads its log
// (each range bounded: etcd 3.4 visits every key of a range's span whatever its
// limit); keys read, and the time it took in `seconds`.
inline std::size_t raw_log_read(store::etcd::Client& client, const std::string& prefix,
                                std::uint64_t revisions, std::uint64_t page, double& seconds) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::size_t keys = 0;
  for (std::uint64_t first = 1; first <= revisions; first += page) {
    const auto last = std::min(revisions, first + page - 1);
    const auto r = client.range(prefix + "v/" + padded_number(first, 20),
                                prefix + "v/" + padded_number(last + 1, 20));
    if (r.status != store::etcd::CallStatus::kOk)
      throw std::runtime_error("raw range read failed: " + r.message);
    keys += r.kvs.size();
  }
  seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return keys;
}

// The largest backend (etcd's dbSize) over the members that answer.
inline std::int64_t largest_backend_bytes(store::etcd::Client& client) {
  std::int64_t most = 0;
  for (const auto& m : client.status()) most = std::max(most, m.db_size);
  return most;
}

}  // namespace cdemo::bench
