// Corrections store: durable commits per second (1 and 8 submitters that each wait
// for every reply) and the delay from a submission to its arrival at 10 robot
// processes (p50/p99). The store and the robots are real processes on loopback UDP.
// The *WithoutFlush runs are not durable (database on tmpfs): they show what DDS
// and the store's own work cost, so that the disk's share can be read off.
// BENCH_STORE_LOG=info shows the store's own figures (batch sizes, commit time);
// KEEP_BENCH_DIR=1 keeps its files in $TMPDIR afterwards.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/store_client/store_client.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

int bench_domain() { return 20 + static_cast<int>((getpid() + 101) % 200); }

// With $CDEMO_BENCH_PKI (a make-certs.sh folder with store and robot-1), every
// participant runs DDS Security: the cost of security (docs/security.md).
std::string bench_security_dir(const char* identity) {
  const char* pki = std::getenv("CDEMO_BENCH_PKI");
  return pki == nullptr ? std::string() : std::string(pki) + "/" + identity;
}

cdemo::dds::DdsOptions bench_dds_options() {
  cdemo::dds::DdsOptions options;
  options.domain_id = bench_domain();
  options.security_dir = bench_security_dir("robot-1");
  return options;
}

class Child {
 public:
  Child(const std::string& program, std::vector<std::string> args, const std::string& log) {
    pid_ = fork();
    if (pid_ == 0) {
      std::FILE* f = std::freopen(log.c_str(), "w", stderr);
      (void)f;
      std::vector<char*> argv{const_cast<char*>(program.c_str())};
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(program.c_str(), argv.data());
      _exit(127);
    }
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  void stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 500; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(10ms);
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

struct Fixture {
  fs::path dir;
  std::unique_ptr<Child> store;
  std::unique_ptr<cdemo::dds::Participant> participant;
  std::unique_ptr<cdemo::store_client::StoreClient> client;

  // `base`: where the database lives; on tmpfs a flush costs nothing.
  explicit Fixture(const std::string& name, const fs::path& base = fs::temp_directory_path()) {
    dir = base / ("cdemo_store_bench_" + std::to_string(getpid()) + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::vector<std::string> args{
        "--db",        (dir / "bench.db").string(),
        "--domain",    std::to_string(bench_domain()),
        "--log-level", std::getenv("BENCH_STORE_LOG") ? std::getenv("BENCH_STORE_LOG") : "warn"};
    if (const auto sec = bench_security_dir("store"); !sec.empty()) {
      args.insert(args.end(), {"--security-dir", sec});
    }
    store = std::make_unique<Child>(CDEMO_STORE_BINARY, args, (dir / "store.log").string());
    participant = std::make_unique<cdemo::dds::Participant>(bench_dds_options(), "store_bench");
    client = std::make_unique<cdemo::store_client::StoreClient>(*participant, 77,
                                                                cdemo::core::DecisionConfig{});
    if (!client->wait_for_store(10s)) throw std::runtime_error("store not reachable");
  }
  ~Fixture() {
    client.reset();
    participant.reset();
    store.reset();
    if (std::getenv("KEEP_BENCH_DIR") == nullptr) fs::remove_all(dir);
  }
};

cdemo::core::ObservedState random_state(std::mt19937_64& rng) {
  cdemo::core::DecisionConfig config;
  std::uniform_real_distribution<float> d(0.0F, 4.0F);
  auto s = cdemo::core::make_open_state(config, 0.3F, 2.0F);
  for (auto& x : s.slot_dist) x = d(rng);
  s.time_ns = std::chrono::steady_clock::now().time_since_epoch().count();
  return s;
}

std::unique_ptr<Fixture> g_fixture;

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return -1.0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1,
                         static_cast<std::size_t>(p * static_cast<double>(values.size())))];
}

// Each benchmark thread is one submitter that waits for every reply. Reports the
// rate, and each submitter's round-trip p50/p99 averaged over the submitters.
// `client` is called inside the loop: Google Benchmark's threads meet at its start,
// and only then has thread 0 set up what they share.
template <typename GetClient>
void submit_until_done(benchmark::State& state, GetClient client) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(state.thread_index()) + 1);
  std::vector<double> round_trip_us;
  round_trip_us.reserve(1 << 16);
  std::int64_t failed = 0;
  for (auto _ : state) {
    const auto sent = std::chrono::steady_clock::now();
    const auto outcome =
        client().add(cdemo::core::DecisionPoint::kAction, random_state(rng),
                     cdemo::core::Choice{cdemo::core::Action::kShoot, -1}, 1, "bench", 10s);
    round_trip_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - sent).count());
    if (!outcome.accepted()) ++failed;
  }
  state.SetItemsProcessed(state.iterations());
  using benchmark::Counter;
  state.counters["failed"] = Counter(static_cast<double>(failed), Counter::kAvgThreads);
  state.counters["p50_us"] = Counter(percentile(round_trip_us, 0.50), Counter::kAvgThreads);
  state.counters["p99_us"] = Counter(percentile(round_trip_us, 0.99), Counter::kAvgThreads);
}

// Submitters share one participant and one client (threads of one teacher tool).
void shared_client(benchmark::State& state, const fs::path& base) {
  if (state.thread_index() == 0) g_fixture = std::make_unique<Fixture>("commits", base);
  submit_until_done(state,
                    []() -> cdemo::store_client::StoreClient& { return *g_fixture->client; });
  if (state.thread_index() == 0) g_fixture.reset();
}

// One DDS participant and client per submitter, as robots or teacher stations have.
void own_clients(benchmark::State& state, const fs::path& base) {
  if (state.thread_index() == 0) g_fixture = std::make_unique<Fixture>("own_clients", base);
  auto participant = std::make_unique<cdemo::dds::Participant>(
      bench_dds_options(), "submitter" + std::to_string(state.thread_index()));
  auto client = std::make_unique<cdemo::store_client::StoreClient>(
      *participant, static_cast<std::uint32_t>(100 + state.thread_index()),
      cdemo::core::DecisionConfig{});
  if (!client->wait_for_store(10s)) state.SkipWithError("store not reachable");
  submit_until_done(state, [&]() -> cdemo::store_client::StoreClient& { return *client; });
  client.reset();
  participant.reset();
  if (state.thread_index() == 0) g_fixture.reset();
}

void BM_DurableCommits(benchmark::State& state) { shared_client(state, fs::temp_directory_path()); }
BENCHMARK(BM_DurableCommits)->Threads(1)->Threads(8)->UseRealTime()->MinTime(2.0);

void BM_DurableCommitsOwnClients(benchmark::State& state) {
  own_clients(state, fs::temp_directory_path());
}
BENCHMARK(BM_DurableCommitsOwnClients)->Threads(8)->UseRealTime()->MinTime(2.0);

// One client that does not wait: 2,000 add_async submissions in flight at once, as
// a robot sends its corrections. Shows what group commit gives when the batches are
// not capped by the number of waiting submitters.
void BM_DurableCommitsPipelined(benchmark::State& state) {
  Fixture fixture("pipelined");
  std::mt19937_64 rng(9);
  constexpr int kInFlight = 2000;
  std::int64_t committed = 0;
  for (auto _ : state) {
    for (int i = 0; i < kInFlight; ++i) {
      fixture.client->add_async(cdemo::core::DecisionPoint::kAction, random_state(rng),
                                cdemo::core::Choice{cdemo::core::Action::kShoot, -1}, 1, "bench");
    }
    if (!fixture.client->wait_idle(60s)) {
      state.SkipWithError("submissions not acknowledged within 60 s");
      break;
    }
    committed += kInFlight;
  }
  state.counters["commits_per_s"] =
      benchmark::Counter(static_cast<double>(committed), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DurableCommitsPipelined)->Iterations(3)->UseRealTime()->Unit(benchmark::kMillisecond);

// NOT durable: the same store with its database on tmpfs, where a flush is free.
// The ceiling that DDS and the store's CPU work leave, for comparison.
void BM_CommitsWithoutFlush(benchmark::State& state) { shared_client(state, "/dev/shm"); }
BENCHMARK(BM_CommitsWithoutFlush)->Threads(1)->Threads(8)->UseRealTime()->MinTime(2.0);

void BM_CommitsWithoutFlushOwnClients(benchmark::State& state) { own_clients(state, "/dev/shm"); }
BENCHMARK(BM_CommitsWithoutFlushOwnClients)->Threads(8)->UseRealTime()->MinTime(2.0);

void BM_PropagationTo10Robots(benchmark::State& state) {
  Fixture fixture("propagation");
  constexpr int kRobots = 10;
  std::vector<std::unique_ptr<Child>> robots;
  for (int r = 0; r < kRobots; ++r) {
    robots.push_back(std::make_unique<Child>(
        CDEMO_STORE_BENCH_ROBOT,
        std::vector<std::string>{"--domain", std::to_string(bench_domain()), "--robot-id",
                                 std::to_string(r + 1), "--out",
                                 (fixture.dir / ("robot" + std::to_string(r))).string()},
        (fixture.dir / ("robot" + std::to_string(r) + ".log")).string()));
  }
  for (int r = 0; r < kRobots; ++r) {
    const auto ready = fixture.dir / ("robot" + std::to_string(r) + ".ready");
    for (int i = 0; i < 1000 && !fs::exists(ready); ++i) std::this_thread::sleep_for(10ms);
  }
  std::this_thread::sleep_for(1500ms);  // discovery of every robot's reader
  std::mt19937_64 rng(5);
  int sent = 0;
  for (auto _ : state) {
    for (int i = 0; i < 400; ++i) {
      const auto outcome = fixture.client->add(
          cdemo::core::DecisionPoint::kAction, random_state(rng),
          cdemo::core::Choice{cdemo::core::Action::kShoot, -1}, 1, "bench", 10s);
      if (outcome.accepted()) ++sent;
      std::this_thread::sleep_for(5ms);  // a busy teaching session, far above human pace
    }
  }
  std::this_thread::sleep_for(500ms);
  std::vector<double> delays_ms;
  for (int r = 0; r < kRobots; ++r) {
    robots[static_cast<std::size_t>(r)]->stop();
    std::ifstream in(fixture.dir / ("robot" + std::to_string(r)));
    long long ns = 0;
    while (in >> ns) delays_ms.push_back(static_cast<double>(ns) / 1e6);
  }
  state.counters["p50_ms"] = percentile(delays_ms, 0.50);
  state.counters["p99_ms"] = percentile(delays_ms, 0.99);
  state.counters["max_ms"] = percentile(delays_ms, 1.0);
  state.counters["arrivals"] = static_cast<double>(delays_ms.size());
  state.counters["expected"] = static_cast<double>(sent * kRobots);
}
BENCHMARK(BM_PropagationTo10Robots)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
