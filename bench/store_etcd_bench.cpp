// The etcd engine against raw etcd Txns of the same keys from the same client library,
// measured in the same run on the same cluster (docs/store.md, "The etcd engine's
// figures"): one waiting committer, pipelined batches, bytes per correction in the
// backend, and the time to open (load) and catch up from revision 0.
// Starts its own cluster (--members, data in a temporary folder) unless
// --etcd-endpoints names one.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/store/etcd_store.hpp"
#include "corrections_store/etcd_fixture.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace store = cdemo::store;
namespace etcd = cdemo::store::etcd;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

store::ChangeRequest add(std::mt19937_64& rng, std::uint64_t request_id,
                         const cdemo::core::DecisionConfig& config) {
  std::uniform_real_distribution<float> dist(0.0F, static_cast<float>(config.max_range_m));
  store::ChangeRequest r;
  r.client_id = 1;
  r.incarnation = 77;
  r.request_id = request_id;
  r.op = store::ChangeOp::kAdd;
  r.point = cdemo::core::DecisionPoint::kAction;
  r.state = cdemo::core::make_open_state(config, 0.2F, 2.5F);
  for (auto& d : r.state.slot_dist) d = dist(rng);
  r.choice = cdemo::core::Choice{cdemo::core::Action::kShoot, -1};
  r.author_robot = 3;
  r.teacher = "bench";
  return r;
}

// The raw floor: a Txn with the same compares and puts as one commit of `n` adds
// (version, history and request keys of about the same sizes, and the head).
double raw_txns(etcd::Client& client, const std::string& prefix, int txns, int n,
                std::vector<double>& latencies_ms) {
  const std::string value(96, 'v');
  std::int64_t head_mod = 0;
  std::uint64_t next = 1;
  const auto start = Clock::now();
  for (int t = 0; t < txns; ++t) {
    std::vector<etcd::Compare> compares{
        {prefix + "head", etcd::Compare::Target::kModRevision, head_mod}};
    std::vector<etcd::Op> puts;
    for (int i = 0; i < n; ++i, ++next) {
      const auto id = std::to_string(next);
      compares.push_back({prefix + "q/" + id, etcd::Compare::Target::kVersion, 0});
      puts.push_back({etcd::Op::Kind::kPut, prefix + "v/" + id, value, {}});
      puts.push_back({etcd::Op::Kind::kPut, prefix + "c/" + id, id, {}});
      puts.push_back({etcd::Op::Kind::kPut, prefix + "q/" + id, id, {}});
    }
    puts.push_back({etcd::Op::Kind::kPut, prefix + "head", std::string(80, 'h'), {}});
    const auto t0 = Clock::now();
    const auto r = client.txn(compares, puts);
    latencies_ms.push_back(seconds_since(t0) * 1e3);
    if (r.status != etcd::CallStatus::kOk || !r.succeeded) {
      std::fprintf(stderr, "raw txn failed: %s\n", r.message.c_str());
      return 0;
    }
    head_mod = r.header_revision;
  }
  return static_cast<double>(txns) * n / seconds_since(start);
}

double engine_commits(store::EtcdStore& s, int commits, int n, std::uint64_t& request,
                      std::vector<double>& latencies_ms, const cdemo::core::DecisionConfig& config,
                      std::mt19937_64& rng) {
  const auto start = Clock::now();
  for (int t = 0; t < commits; ++t) {
    std::vector<store::ChangeRequest> batch;
    for (int i = 0; i < n; ++i) batch.push_back(add(rng, ++request, config));
    const auto t0 = Clock::now();
    const auto out = s.commit(batch);
    latencies_ms.push_back(seconds_since(t0) * 1e3);
    if (out.back().status != store::ChangeOutcome::Status::kCommitted) {
      std::fprintf(stderr, "commit failed: %s\n", out.back().reason.c_str());
      return 0;
    }
  }
  return static_cast<double>(commits) * n / seconds_since(start);
}

std::int64_t backend_bytes(etcd::Client& client) {
  std::int64_t most = 0;
  for (const auto& m : client.status()) most = std::max(most, m.db_size);
  return most;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"store_etcd_bench: the etcd engine beside raw etcd Txns of the same keys"};
  int members = 3;
  int single = 300;
  int batched = 100;
  int batch = 40;
  int fill = 20000;
  std::string endpoints;
  app.add_option("--members", members, "members of the cluster it starts")->capture_default_str();
  app.add_option("--single", single, "one waiting committer: commits of one add")
      ->capture_default_str();
  app.add_option("--batched", batched, "pipelined: commits of --batch adds")->capture_default_str();
  app.add_option("--batch", batch, "adds per pipelined commit (the engine's group is 40)")
      ->capture_default_str();
  app.add_option("--fill", fill, "corrections for the size and load figures")
      ->capture_default_str();
  app.add_option("--etcd-endpoints", endpoints, "a running cluster instead (comma-separated)");
  CLI11_PARSE(app, argc, argv);

  cdemo::test::TempDir dir;
  std::unique_ptr<cdemo::etcd_test::EtcdCluster> cluster;
  store::EtcdStoreOptions options;
  if (endpoints.empty()) {
    cluster = std::make_unique<cdemo::etcd_test::EtcdCluster>(
        dir, cdemo::etcd_test::EtcdCluster::Options{members, 0});
    if (!cluster->wait_ready()) {
      std::fprintf(stderr, "etcd did not become ready\n");
      return 1;
    }
    options.client.endpoints = cluster->endpoints();
  } else {
    options.client.endpoints.clear();
    std::size_t from = 0;
    while (from <= endpoints.size()) {
      const auto comma = std::min(endpoints.find(',', from), endpoints.size());
      options.client.endpoints.push_back(endpoints.substr(from, comma - from));
      from = comma + 1;
    }
  }
  const cdemo::core::DecisionConfig config;
  std::mt19937_64 rng(1);
  auto raw_client = etcd::Client::connect(options.client);
  if (!raw_client) return 1;
  const std::string run = std::to_string(Clock::now().time_since_epoch().count());
  double load = 0;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load) != 1) load = 0;
    std::fclose(f);
  }
  std::printf("load average %.2f at the start\n", load);

  options.prefix = "/bench-" + run + "/single/";
  auto s = store::EtcdStore::open(options);
  if (!s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return 1;
  }
  std::uint64_t request = 0;
  std::vector<double> raw_lat;
  std::vector<double> eng_lat;
  // Warm-up, then the floor in two halves around the engine (so that neither gets the
  // quieter part of the run).
  std::vector<double> warm;
  (void)raw_txns(*raw_client.value(), "/bench-" + run + "/warm/", 50, 1, warm);
  const double raw1a =
      raw_txns(*raw_client.value(), "/bench-" + run + "/raw1a/", single / 2, 1, raw_lat);
  const double eng1 = engine_commits(*s.value(), single, 1, request, eng_lat, config, rng);
  const double raw1b =
      raw_txns(*raw_client.value(), "/bench-" + run + "/raw1b/", single / 2, 1, raw_lat);
  const double raw1 = raw1a > 0 && raw1b > 0 ? 2.0 / (1.0 / raw1a + 1.0 / raw1b) : 0;
  std::printf(
      "one waiting committer (%d members): engine %.0f/s (p50 %.2f ms, p99 %.2f ms), raw Txn "
      "%.0f/s (p50 %.2f, p99 %.2f): ratio %.2f (target >= 0.7)\n",
      members, eng1, percentile(eng_lat, 0.5), percentile(eng_lat, 0.99), raw1,
      percentile(raw_lat, 0.5), percentile(raw_lat, 0.99), raw1 > 0 ? eng1 / raw1 : 0);
  raw_lat.clear();
  eng_lat.clear();
  const double rawna =
      raw_txns(*raw_client.value(), "/bench-" + run + "/rawna/", batched / 2, batch, raw_lat);
  const double engn = engine_commits(*s.value(), batched, batch, request, eng_lat, config, rng);
  const double rawnb =
      raw_txns(*raw_client.value(), "/bench-" + run + "/rawnb/", batched / 2, batch, raw_lat);
  const double rawn = rawna > 0 && rawnb > 0 ? 2.0 / (1.0 / rawna + 1.0 / rawnb) : 0;
  std::printf(
      "batches of %d: engine %.0f corrections/s (p50 %.2f ms), raw Txn %.0f/s (p50 %.2f ms): "
      "ratio %.2f (target >= 0.5)\n",
      batch, engn, percentile(eng_lat, 0.5), rawn, percentile(raw_lat, 0.5),
      rawn > 0 ? engn / rawn : 0);

  // Size and load: a fresh prefix filled with --fill corrections.
  options.prefix = "/bench-" + run + "/fill/";
  (void)raw_client.value()->compact(raw_client.value()->range("x").header_revision);
  (void)raw_client.value()->defragment_all();
  const auto before = backend_bytes(*raw_client.value());
  auto filled = store::EtcdStore::open(options);
  if (!filled) return 1;
  std::uint64_t fill_request = 0;
  const auto fill_start = Clock::now();
  for (int done = 0; done < fill; done += 200) {
    std::vector<store::ChangeRequest> b;
    for (int i = 0; i < 200; ++i) b.push_back(add(rng, ++fill_request, config));
    (void)filled.value()->commit(b);
  }
  const double fill_s = seconds_since(fill_start);
  (void)raw_client.value()->compact(raw_client.value()->range("x").header_revision);
  (void)raw_client.value()->defragment_all();
  const auto after = backend_bytes(*raw_client.value());
  std::printf(
      "filled %d corrections in %.1f s (%.0f/s through commit()); backend %lld -> %lld bytes "
      "after compaction+defrag: %.0f bytes per correction (target <= 1000)\n",
      fill, fill_s, fill / fill_s, static_cast<long long>(before), static_cast<long long>(after),
      static_cast<double>(after - before) / fill);
  const auto open_start = Clock::now();
  auto reopened = store::EtcdStore::open(options);
  const double open_s = seconds_since(open_start);
  if (!reopened) return 1;
  const auto stats_start = Clock::now();
  const auto st = reopened.value()->stats();
  const double stats_ms = seconds_since(stats_start) * 1e3;
  const auto catch_start = Clock::now();
  std::size_t caught = 0;
  reopened.value()->each_newest_after(0, [&](const cdemo::core::Correction&) { ++caught; });
  const double catch_ms = seconds_since(catch_start) * 1e3;
  std::printf(
      "open (loads the log) %.2f s for %llu revisions; stats %.2f ms; catch-up from 0: %zu "
      "corrections in %.1f ms (from memory, after the open)\n",
      open_s, static_cast<unsigned long long>(st.revision), stats_ms, caught, catch_ms);
  return 0;
}
