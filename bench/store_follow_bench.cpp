// store_follow_bench (issue 23): how soon a change committed through gateway A is
// published by gateway B, two gateways in front of one 3-member etcd cluster (started
// here on loopback ports), each on a DDS domain of its own. A submitter on A's domain
// adds a correction and waits for A's acknowledgement; a reader on B's domain notes
// when B publishes that revision. B follows A by the etcd watch (now) and by the poll
// of status_period / 5 that came before it, in the same run; the floor is raw etcd: a
// put by one client seen by another client's watch.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "cdemo/dds/topics.hpp"
#include "cdemo/store/etcd_local_cluster.hpp"
#include "cdemo/store/etcd_store.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/store_service/service.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

#ifndef CDEMO_ETCD_SERVER
#define CDEMO_ETCD_SERVER "etcd"
#endif

struct Figures {
  double p50_ms = 0;
  double p99_ms = 0;
  std::size_t samples = 0;
};

Figures figures_of(std::vector<double> ms) {
  Figures f;
  f.samples = ms.size();
  if (ms.empty()) return f;
  std::sort(ms.begin(), ms.end());
  f.p50_ms = ms[ms.size() / 2];
  f.p99_ms = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  return f;
}

void print(const char* what, const Figures& f) {
  std::printf("%-34s p50 %7.2f ms  p99 %7.2f ms  (%zu samples)\n", what, f.p50_ms, f.p99_ms,
              f.samples);
}

// Arrival times by revision (etcd's, or the store's), with a wait for one.
class Arrivals {
 public:
  void note(std::uint64_t revision) {
    {
      std::lock_guard lock(mutex_);
      at_.emplace(revision, Clock::now());
    }
    arrived_.notify_all();
  }
  std::optional<Clock::time_point> wait(std::uint64_t revision, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!arrived_.wait_for(lock, timeout, [&] { return at_.count(revision) != 0; })) return {};
    return at_[revision];
  }

 private:
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::map<std::uint64_t, Clock::time_point> at_;
};

double ms_between(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

// Raw etcd: one client puts, another client's watch sees it.
Figures raw_watch_floor(const cdemo::store::etcd::LocalCluster& cluster, int count,
                        std::mt19937_64& rng) {
  auto writer = cluster.client();
  auto reader = cluster.client();
  Arrivals arrivals;
  auto watch = reader->watch("/floor/key", 1, [&](const cdemo::store::etcd::WatchEvent& e) {
    if (e.kind == cdemo::store::etcd::WatchEvent::Kind::kPut) {
      arrivals.note(static_cast<std::uint64_t>(e.revision));
    }
  });
  std::this_thread::sleep_for(200ms);  // the watch is set up
  std::uniform_int_distribution<int> pause_ms(0, 30);
  std::vector<double> ms;
  for (int i = 0; i < count; ++i) {
    using cdemo::store::etcd::Op;
    auto put = writer->txn({}, {Op{Op::Kind::kPut, "/floor/key", std::to_string(i), {}}});
    const auto done = Clock::now();
    if (put.status != cdemo::store::etcd::CallStatus::kOk) continue;
    if (auto at = arrivals.wait(static_cast<std::uint64_t>(put.header_revision), 5s)) {
      ms.push_back(ms_between(done, *at));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(rng)));
  }
  return figures_of(ms);
}

std::unique_ptr<cdemo::store::EtcdStore> open_store(const cdemo::store::etcd::LocalCluster& cluster,
                                                    const std::string& prefix) {
  cdemo::store::EtcdStoreOptions o;
  o.client.endpoints = cluster.endpoints();
  o.prefix = prefix;
  auto opened = cdemo::store::EtcdStore::open(o);
  if (!opened) throw std::runtime_error("open " + prefix + ": " + opened.error().message);
  return std::move(opened).value();
}

// Gateway A on domain `domain`, gateway B on `domain + 1`; from A's acknowledgement to
// B's publication, ms.
Figures gateway_follow(const cdemo::store::etcd::LocalCluster& cluster, int domain, int count,
                       bool by_watch, std::mt19937_64& rng) {
  const std::string prefix = by_watch ? "/follow-watch/" : "/follow-poll/";
  auto store_a = open_store(cluster, prefix);
  auto store_b = open_store(cluster, prefix);
  cdemo::dds::DdsOptions dds_a;
  dds_a.domain_id = domain;
  cdemo::dds::DdsOptions dds_b = dds_a;
  dds_b.domain_id = domain + 1;
  cdemo::dds::Participant participant_a(dds_a, "gateway_a");
  cdemo::dds::Participant participant_b(dds_b, "gateway_b");
  cdemo::store_service::ServiceOptions options;
  options.follow_by_watch = by_watch;
  Arrivals published_by_b;
  cdemo::dds::Reader<cdemo::msg::CorrectionPubSubType> on_b(
      participant_b, cdemo::dds::kCorrectionsTopic, cdemo::dds::kCorrectionsReaderProfile,
      [&](const cdemo::msg::Correction& c, const auto&) { published_by_b.note(c.revision()); });
  cdemo::store_service::StoreService gateway_a(participant_a, *store_a, options);
  cdemo::store_service::StoreService gateway_b(participant_b, *store_b, options);
  cdemo::store_client::StoreClient submitter(participant_a, 5, cdemo::core::DecisionConfig{});
  if (!submitter.wait_for_store(10s)) throw std::runtime_error("gateway A not reachable");
  std::this_thread::sleep_for(500ms);  // B's reader matched
  const cdemo::core::DecisionConfig config;
  std::uniform_real_distribution<float> dist(0.0F, static_cast<float>(config.max_range_m));
  std::uniform_int_distribution<int> pause_ms(0, 30);
  std::vector<double> ms;
  for (int i = 0; i < count; ++i) {
    auto state = cdemo::core::make_open_state(config, 0.1F, 2.5F);
    for (auto& d : state.slot_dist) d = dist(rng);
    const auto out =
        submitter.add(cdemo::core::DecisionPoint::kAction, state,
                      cdemo::core::Choice{cdemo::core::Action::kShoot, -1}, 1, "bench", 5s);
    const auto acked = Clock::now();
    if (!out.accepted()) continue;
    if (auto at = published_by_b.wait(out.revision, 5s)) ms.push_back(ms_between(acked, *at));
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(rng)));
  }
  return figures_of(ms);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"store_follow_bench: gateway B publishing what gateway A committed (etcd)"};
  int count = 200;
  int domain = 20 + static_cast<int>((getpid() + 57) % 180);
  app.add_option("--count", count, "changes per figure")->check(CLI::Range(10, 100000));
  app.add_option("--domain", domain, "DDS domain of gateway A (B: the next)")
      ->check(CLI::Range(0, 230));
  CLI11_PARSE(app, argc, argv);
  std::string folder = (fs::temp_directory_path() / "cdemo_follow_bench.XXXXXX").string();
  if (mkdtemp(folder.data()) == nullptr) {
    std::perror("mkdtemp");
    return 1;
  }
  int status = 0;
  try {
    cdemo::store::etcd::LocalCluster cluster(
        folder, cdemo::store::etcd::LocalCluster::Options{3, 0, CDEMO_ETCD_SERVER});
    if (!cluster.wait_ready()) throw std::runtime_error("the etcd cluster did not become ready");
    std::mt19937_64 rng(23);
    const auto floor = raw_watch_floor(cluster, count, rng);
    const auto watch = gateway_follow(cluster, domain, count, true, rng);
    const auto poll = gateway_follow(cluster, domain, count, false, rng);
    print("floor: raw etcd put -> watch", floor);
    print("A acknowledged -> B published, watch", watch);
    print("A acknowledged -> B published, poll", poll);
    std::printf("watch / poll: p50 %.3f  p99 %.3f;  watch - floor: p50 %+.2f ms  p99 %+.2f ms\n",
                watch.p50_ms / poll.p50_ms, watch.p99_ms / poll.p99_ms, watch.p50_ms - floor.p50_ms,
                watch.p99_ms - floor.p99_ms);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "store_follow_bench: %s\n", e.what());
    status = 1;
  }
  fs::remove_all(folder);
  return status;
}
