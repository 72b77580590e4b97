// Corrections store: durable commits per second (1 and 8 submitters that each wait
// for every reply, and 1 pipelined client) and the delay from a submission to its
// arrival at 10 robot processes (p50/p99). The store and the robots are real
// processes. Each figure is printed beside a floor measured in the same run (issue
// 16): a device flush, a raw Fast DDS request/reply round trip and fan-out on the same
// types and QoS profiles, and plain SQLite inserts of the store's rows; the summary at
// the end gives figure, floor, ratio and target.
// The *WithoutFlush runs are not durable (database on tmpfs): they show what DDS
// and the store's own work cost, so that the disk's share can be read off.
// Options before the Google Benchmark ones: --domain N, --participant-profile NAME
// (cdemo_loopback, cdemo_lan ...), --qos-file FILE; every process of the run uses them.
// BENCH_STORE_LOG=info shows the store's own figures (batch sizes, commit time);
// KEEP_BENCH_DIR=1 keeps its files in $TMPDIR afterwards.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "store_bench_topics.hpp"
#include "store_floors.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Where every process of the run joins DDS (--domain, --participant-profile,
// --qos-file); the domain defaults to one picked from the pid.
struct BenchDds {
  int domain = -1;
  std::string profile = cdemo::dds::kLoopbackParticipantProfile;
  std::string qos_file;
};
BenchDds g_dds;

int bench_domain() {
  return g_dds.domain >= 0 ? g_dds.domain : 20 + static_cast<int>((getpid() + 101) % 200);
}

// The DDS options of a child process, in its command-line form.
std::vector<std::string> dds_args() {
  std::vector<std::string> args{"--domain", std::to_string(bench_domain()), "--participant-profile",
                                g_dds.profile};
  if (!g_dds.qos_file.empty()) args.insert(args.end(), {"--qos-file", g_dds.qos_file});
  return args;
}

// Floors and figures of this run, for the summary printed at the end.
std::map<std::string, double> g_figures;

// With $CDEMO_BENCH_PKI (a make-certs.sh folder with store and robot-1), every
// participant runs DDS Security: the cost of security (docs/security.md).
std::string bench_security_dir(const char* identity) {
  const char* pki = std::getenv("CDEMO_BENCH_PKI");
  return pki == nullptr ? std::string() : std::string(pki) + "/" + identity;
}

cdemo::dds::DdsOptions bench_dds_options() {
  cdemo::dds::DdsOptions options;
  options.domain_id = bench_domain();
  options.participant_profile = g_dds.profile;
  options.qos_file = g_dds.qos_file;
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
  // `extra`: more store options; `log_level` overrides $BENCH_STORE_LOG.
  explicit Fixture(const std::string& name, const fs::path& base = fs::temp_directory_path(),
                   const std::vector<std::string>& extra = {}, const char* log_level = nullptr) {
    dir = base / ("cdemo_store_bench_" + std::to_string(getpid()) + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    const char* level = log_level != nullptr             ? log_level
                        : std::getenv("BENCH_STORE_LOG") ? std::getenv("BENCH_STORE_LOG")
                                                         : "warn";
    std::vector<std::string> args{"--db", (dir / "bench.db").string(), "--log-level", level};
    const auto dds = dds_args();
    args.insert(args.end(), dds.begin(), dds.end());
    args.insert(args.end(), extra.begin(), extra.end());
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
    stop_store();
    if (std::getenv("KEEP_BENCH_DIR") == nullptr) fs::remove_all(dir);
  }
  // Stops the store (SIGTERM) and returns its log.
  std::string stop_store() {
    client.reset();
    participant.reset();
    store.reset();
    std::ifstream in(dir / "store.log");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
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

using cdemo::bench::percentile;

// The floor of a durable acknowledgement: a page written and fdatasync'ed in the
// folder of the store's database. range(0): idle microseconds before each flush (back
// to back is a store under load; 5 ms is the propagation run's pace).
void BM_FloorDeviceFlush(benchmark::State& state) {
  const auto idle = std::chrono::microseconds(state.range(0));
  std::vector<double> times;
  for (auto _ : state) times = cdemo::bench::flush_times_us(fs::temp_directory_path(), 400, idle);
  const std::string name = idle.count() > 0 ? "flush_idle" : "flush";
  g_figures[name + "_p50_us"] = state.counters["p50_us"] = percentile(times, 0.50);
  g_figures[name + "_p99_us"] = state.counters["p99_us"] = percentile(times, 0.99);
}
BENCHMARK(BM_FloorDeviceFlush)
    ->ArgName("idle_us")
    ->Arg(0)
    ->Arg(5000)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The floor of a waiting submitter's DDS share: a raw Fast DDS request/reply round
// trip between this process and an echo process, with the store's types, QoS profiles
// and reply filter (first field = client id), and nothing behind it.
void BM_FloorDdsRoundTrip(benchmark::State& state) {
  const auto dir =
      fs::temp_directory_path() / ("cdemo_store_bench_echo_" + std::to_string(getpid()));
  fs::create_directories(dir);
  auto args = dds_args();
  args.insert(args.end(), {"--robot-id", "1", "--out", (dir / "echo").string(), "--echo"});
  Child echo(CDEMO_STORE_BENCH_ROBOT, args, (dir / "echo.log").string());
  cdemo::dds::Participant participant(bench_dds_options(), "store_bench_echo");
  constexpr std::uint32_t kClient = 4242;
  std::mutex mutex;
  std::condition_variable answered;
  std::uint64_t last_answer = 0;
  cdemo::dds::Writer<cdemo::msg::CorrectionSubmitPubSubType> requests(
      participant, cdemo::bench::kEchoRequestTopic, cdemo::dds::kCommandWriterProfile);
  cdemo::dds::Reader<cdemo::msg::CorrectionReplyPubSubType> replies(
      participant, cdemo::bench::kEchoReplyTopic, cdemo::dds::kCommandReaderProfile,
      [&](const cdemo::msg::CorrectionReply& r, const auto& /*info*/) {
        std::lock_guard lock(mutex);
        last_answer = std::max(last_answer, r.request_id());
        answered.notify_all();
      },
      {}, kClient);
  for (int i = 0; i < 1000 && (requests.matched() == 0 || replies.matched() == 0); ++i)
    std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(300ms);  // the echo's reader and writer both matched
  std::mt19937_64 rng(3);
  cdemo::msg::CorrectionSubmit request;
  request.client_id(kClient);
  request.op(cdemo::msg::OP_ADD);
  std::vector<double> round_trip_us;
  std::uint64_t id = 0;
  for (auto _ : state) {
    request.request_id(++id);
    const auto sent = std::chrono::steady_clock::now();
    if (!requests.write(request)) {
      state.SkipWithError("echo request not written");
      break;
    }
    std::unique_lock lock(mutex);
    if (!answered.wait_for(lock, 2s, [&] { return last_answer >= id; })) {
      state.SkipWithError("no echo within 2 s");
      break;
    }
    round_trip_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - sent).count());
  }
  g_figures["rtt_p50_us"] = state.counters["p50_us"] = percentile(round_trip_us, 0.50);
  g_figures["rtt_p99_us"] = state.counters["p99_us"] = percentile(round_trip_us, 0.99);
  echo.stop();
  fs::remove_all(dir);
}
BENCHMARK(BM_FloorDdsRoundTrip)->Iterations(2000)->UseRealTime()->Unit(benchmark::kMicrosecond);

// Each benchmark thread is one submitter that waits for every reply. Reports the
// rate, and each submitter's round-trip p50/p99 averaged over the submitters.
// `client` is called inside the loop: Google Benchmark's threads meet at its start,
// and only then has thread 0 set up what they share. `figure`: the name under which
// thread 0 files the rate of all threads for the summary.
std::atomic<std::int64_t> g_done{0};

template <typename GetClient>
void submit_until_done(benchmark::State& state, GetClient client, const std::string& figure) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(state.thread_index()) + 1);
  std::vector<double> round_trip_us;
  round_trip_us.reserve(1 << 16);
  std::int64_t failed = 0;
  std::int64_t done = 0;
  constexpr int kMaxFailuresInARow = 3;
  int failed_in_a_row = 0;
  std::chrono::steady_clock::time_point start;
  for (auto _ : state) {
    if (done == 0) start = std::chrono::steady_clock::now();
    const auto sent = std::chrono::steady_clock::now();
    const auto outcome = client().add(cdemo::core::DecisionPoint::kAction, random_state(rng),
                                      cdemo::bench::taught_choice(static_cast<std::uint64_t>(done)),
                                      1, "bench", 10s);
    round_trip_us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - sent).count());
    ++done;
    if (outcome.accepted()) {
      failed_in_a_row = 0;
      continue;
    }
    ++failed;
    // A submitter whose replies stop coming (seen twice in own-clients runs: the
    // participants' receive threads spun in Fast DDS's processGapMsg, docs/store.md)
    // ends the run with an error instead of waiting 10 s for each remaining iteration.
    if (++failed_in_a_row == kMaxFailuresInARow) {
      state.SkipWithError("3 submissions in a row without a reply in 10 s");
      break;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  g_done.fetch_add(done);
  state.SetItemsProcessed(state.iterations());
  using benchmark::Counter;
  state.counters["failed"] = Counter(static_cast<double>(failed), Counter::kAvgThreads);
  state.counters["p50_us"] = Counter(percentile(round_trip_us, 0.50), Counter::kAvgThreads);
  state.counters["p99_us"] = Counter(percentile(round_trip_us, 0.99), Counter::kAvgThreads);
  // Every thread has added its count once the threads have met at the end; thread 0's
  // own span is the run's (they start and stop together).
  if (state.thread_index() == 0 && !figure.empty()) {
    for (int i = 0; i < 200 && g_done.load() < state.iterations() * state.threads(); ++i)
      std::this_thread::sleep_for(5ms);
    g_figures[figure] = static_cast<double>(g_done.exchange(0)) / seconds;
  }
}

// Submitters share one participant and one client (threads of one teacher tool).
void shared_client(benchmark::State& state, const fs::path& base, const std::string& figure) {
  if (state.thread_index() == 0) g_fixture = std::make_unique<Fixture>("commits", base);
  submit_until_done(
      state, []() -> cdemo::store_client::StoreClient& { return *g_fixture->client; }, figure);
  if (state.thread_index() == 0) g_fixture.reset();
}

// One DDS participant and client per submitter, as robots or teacher stations have.
void own_clients(benchmark::State& state, const fs::path& base, const std::string& figure) {
  if (state.thread_index() == 0) g_fixture = std::make_unique<Fixture>("own_clients", base);
  auto participant = std::make_unique<cdemo::dds::Participant>(
      bench_dds_options(), "submitter" + std::to_string(state.thread_index()));
  auto client = std::make_unique<cdemo::store_client::StoreClient>(
      *participant, static_cast<std::uint32_t>(100 + state.thread_index()),
      cdemo::core::DecisionConfig{});
  if (!client->wait_for_store(10s)) state.SkipWithError("store not reachable");
  // With a figure name, so that thread 0 also takes this run's count out of g_done
  // (without one, it was left there and counted into the next run's rate).
  submit_until_done(
      state, [&]() -> cdemo::store_client::StoreClient& { return *client; }, figure);
  client.reset();
  participant.reset();
  if (state.thread_index() == 0) g_fixture.reset();
}

void BM_DurableCommits(benchmark::State& state) {
  shared_client(state, fs::temp_directory_path(),
                "durable_" + std::to_string(state.threads()) + "_per_s");
}
BENCHMARK(BM_DurableCommits)->Threads(1)->Threads(8)->UseRealTime()->MinTime(2.0);

void BM_DurableCommitsOwnClients(benchmark::State& state) {
  own_clients(state, fs::temp_directory_path(), "durable_own_clients_per_s");
}
BENCHMARK(BM_DurableCommitsOwnClients)->Threads(8)->UseRealTime()->MinTime(2.0);

// A figure from the store's exit log ("N per transaction", "M us in each commit").
double from_log(const std::string& log, const char* pattern) {
  std::smatch m;
  const std::regex re(pattern);
  return std::regex_search(log, m, re) ? std::stod(m[1]) : -1.0;
}

// One client that does not wait: 2,000 add_async submissions in flight at once, as
// a robot sends its corrections. Shows what group commit gives when the batches are
// not capped by the number of waiting submitters. The store's per-writer rate limit
// (--max-rate, 5,000/s by default) is lifted: this run measures the store, not the
// flood guard. Beside it, the engine's cost per addition (the store's commit time
// over its batch size, from its log) and plain SQLite inserts of the same rows in
// batches of the same size, in the same folder.
void BM_DurableCommitsPipelined(benchmark::State& state) {
  Fixture fixture("pipelined", fs::temp_directory_path(), {"--max-rate", "1000000"}, "info");
  std::mt19937_64 rng(9);
  constexpr int kInFlight = 2000;
  std::int64_t committed = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    for (int i = 0; i < kInFlight; ++i) {
      fixture.client->add_async(cdemo::core::DecisionPoint::kAction, random_state(rng),
                                cdemo::bench::taught_choice(static_cast<std::uint64_t>(i)), 1,
                                "bench");
    }
    if (!fixture.client->wait_idle(60s)) {
      state.SkipWithError("submissions not acknowledged within 60 s");
      break;
    }
    committed += kInFlight;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::string log = fixture.stop_store();
  const double batch = from_log(log, R"(([0-9.]+) per transaction)");
  const double commit_us = from_log(log, R"(([0-9.]+) us in each commit)");
  const auto batch_rows = static_cast<std::size_t>(std::max(1.0, batch + 0.5));
  const double floor_per_s =
      cdemo::bench::sqlite_floor_per_s(fixture.dir / "floor.db", 20000, batch_rows);
  g_figures["pipelined_per_s"] = static_cast<double>(committed) / seconds;
  g_figures["pipelined_batch"] = batch;
  g_figures["engine_us_per_add"] = commit_us / std::max(batch, 1.0);
  g_figures["sqlite_us_per_add"] = 1e6 / floor_per_s;
  state.counters["commits_per_s"] =
      benchmark::Counter(static_cast<double>(committed), benchmark::Counter::kIsRate);
  state.counters["batch"] = batch;
  state.counters["engine_us_per_add"] = g_figures["engine_us_per_add"];
  state.counters["sqlite_us_per_add"] = g_figures["sqlite_us_per_add"];
}
BENCHMARK(BM_DurableCommitsPipelined)->Iterations(5)->UseRealTime()->Unit(benchmark::kMillisecond);

// NOT durable: the same store with its database on tmpfs, where a flush is free.
// The ceiling that DDS and the store's CPU work leave, for comparison.
void BM_CommitsWithoutFlush(benchmark::State& state) {
  shared_client(state, "/dev/shm", "tmpfs_" + std::to_string(state.threads()) + "_per_s");
}
BENCHMARK(BM_CommitsWithoutFlush)->Threads(1)->Threads(8)->UseRealTime()->MinTime(2.0);

void BM_CommitsWithoutFlushOwnClients(benchmark::State& state) {
  own_clients(state, "/dev/shm", "tmpfs_own_clients_per_s");
}
BENCHMARK(BM_CommitsWithoutFlushOwnClients)->Threads(8)->UseRealTime()->MinTime(2.0);

// Delays (ms) from files of nanoseconds, one per robot.
std::vector<double> read_delays_ms(const fs::path& dir, int robots, const std::string& suffix) {
  std::vector<double> delays_ms;
  for (int r = 0; r < robots; ++r) {
    std::ifstream in(dir / ("robot" + std::to_string(r) + suffix));
    long long ns = 0;
    while (in >> ns) delays_ms.push_back(static_cast<double>(ns) / 1e6);
  }
  return delays_ms;
}

// The floor first: 400 raw samples (the corrections type and QoS, no store) 5 ms
// apart from this process to the same 10 robot processes; then 400 additions
// through the store, 5 ms apart. Each robot notes both kinds of arrival.
void BM_PropagationTo10Robots(benchmark::State& state) {
  Fixture fixture("propagation");
  constexpr int kRobots = 10;
  std::vector<std::unique_ptr<Child>> robots;
  for (int r = 0; r < kRobots; ++r) {
    auto args = dds_args();
    args.insert(args.end(), {"--robot-id", std::to_string(r + 1), "--out",
                             (fixture.dir / ("robot" + std::to_string(r))).string()});
    robots.push_back(
        std::make_unique<Child>(CDEMO_STORE_BENCH_ROBOT, args,
                                (fixture.dir / ("robot" + std::to_string(r) + ".log")).string()));
  }
  for (int r = 0; r < kRobots; ++r) {
    const auto ready = fixture.dir / ("robot" + std::to_string(r) + ".ready");
    for (int i = 0; i < 1000 && !fs::exists(ready); ++i) std::this_thread::sleep_for(10ms);
  }
  cdemo::dds::Writer<cdemo::msg::CorrectionPubSubType> fan_out(
      *fixture.participant, cdemo::bench::kFanOutTopic, cdemo::dds::kCorrectionsWriterProfile);
  for (int i = 0; i < 1000 && fan_out.matched() < kRobots; ++i) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(1500ms);  // discovery of every robot's reader
  std::mt19937_64 rng(5);
  int sent = 0;
  int raw_sent = 0;
  for (auto _ : state) {
    for (int i = 0; i < 400; ++i) {
      cdemo::core::Correction c;  // a sample the size of the store's, sent now
      c.id = static_cast<std::uint64_t>(i + 1);
      c.state = random_state(rng);
      if (fan_out.write(cdemo::dds::to_msg(c))) ++raw_sent;
      std::this_thread::sleep_for(5ms);
    }
    for (int i = 0; i < 400; ++i) {
      const auto outcome = fixture.client->add(
          cdemo::core::DecisionPoint::kAction, random_state(rng),
          cdemo::bench::taught_choice(static_cast<std::uint64_t>(i)), 1, "bench", 10s);
      if (outcome.accepted()) ++sent;
      std::this_thread::sleep_for(5ms);  // a busy teaching session, far above human pace
    }
  }
  std::this_thread::sleep_for(500ms);
  for (auto& robot : robots) robot->stop();
  const auto delays_ms = read_delays_ms(fixture.dir, kRobots, "");
  const auto raw_ms = read_delays_ms(fixture.dir, kRobots, ".raw");
  state.counters["p50_ms"] = percentile(delays_ms, 0.50);
  g_figures["propagation_p99_ms"] = state.counters["p99_ms"] = percentile(delays_ms, 0.99);
  state.counters["max_ms"] = percentile(delays_ms, 1.0);
  state.counters["arrivals"] = static_cast<double>(delays_ms.size());
  state.counters["expected"] = static_cast<double>(sent * kRobots);
  state.counters["raw_p50_ms"] = percentile(raw_ms, 0.50);
  g_figures["fan_out_p99_ms"] = state.counters["raw_p99_ms"] = percentile(raw_ms, 0.99);
  state.counters["raw_arrivals"] = static_cast<double>(raw_ms.size());
  state.counters["raw_expected"] = static_cast<double>(raw_sent * kRobots);
}
BENCHMARK(BM_PropagationTo10Robots)->Iterations(1)->UseRealTime()->Unit(benchmark::kMillisecond);

// Takes this bench's own options out of argv (Google Benchmark refuses unknown ones).
bool take_options(int& argc, char** argv) {
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& into) {
      if (i + 1 >= argc) return false;
      into = argv[++i];
      return true;
    };
    std::string text;
    if (arg == "--domain") {
      if (!value(text)) return false;
      g_dds.domain = std::stoi(text);
      if (g_dds.domain < 0 || g_dds.domain > 232) return false;
    } else if (arg == "--participant-profile") {
      if (!value(g_dds.profile)) return false;
    } else if (arg == "--qos-file") {
      if (!value(g_dds.qos_file)) return false;
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return true;
}

double figure(const char* name) {
  const auto it = g_figures.find(name);
  return it == g_figures.end() ? -1.0 : it->second;
}

void print_row(const char* what, double value, double floor, double ratio, const char* target,
               bool met) {
  if (value < 0 || floor < 0) {  // a benchmark left out by --benchmark_filter
    std::printf("%-44s %12s %12s %8s  %-10s not measured\n", what, "-", "-", "-", target);
    return;
  }
  std::printf("%-44s %12.1f %12.1f %8.2f  %-10s %s\n", what, value, floor, ratio, target,
              met ? "met" : "NOT met");
}

// Issue 16's store targets, each a ratio of two figures of this run.
void print_summary() {
  std::printf("\nstore_bench summary (domain %d, profile %s)\n", bench_domain(),
              g_dds.profile.c_str());
  std::printf("%-44s %12s %12s %8s  %-10s\n", "figure", "value", "floor", "ratio", "target");
  const double flush = figure("flush_p50_us");
  const double rtt = figure("rtt_p50_us");
  std::printf(
      "floors: flush p50 %.0f us (p99 %.0f), after 5 ms idle p50 %.0f us (p99 %.0f); "
      "raw DDS round trip p50 %.0f us (p99 %.0f)\n",
      flush, figure("flush_p99_us"), figure("flush_idle_p50_us"), figure("flush_idle_p99_us"), rtt,
      figure("rtt_p99_us"));
  const double one = figure("durable_1_per_s");
  const double one_floor = flush > 0 && rtt > 0 ? 1e6 / (flush + rtt) : -1.0;
  print_row("1 waiting submitter, /s (floor 1/(flush+rtt))", one, one_floor, one / one_floor,
            ">= 0.80", one / one_floor >= 0.8);
  const double eight = figure("durable_8_per_s");
  print_row("8 waiting submitters, /s (floor: 1 submitter)", eight, one, eight / one, ">= 5",
            eight / one >= 5.0);
  const double tmpfs_one = figure("tmpfs_1_per_s");
  const double tmpfs_eight = figure("tmpfs_8_per_s");
  if (tmpfs_one > 0 && tmpfs_eight > 0) {
    std::printf(
        "(not durable, database on tmpfs: 1 submitter %.0f/s, 8 submitters %.0f/s, %.2fx)\n",
        tmpfs_one, tmpfs_eight, tmpfs_eight / tmpfs_one);
  }
  const double engine = figure("engine_us_per_add");
  const double sqlite = figure("sqlite_us_per_add");
  std::printf("pipelined: %.1f submissions per transaction\n", figure("pipelined_batch"));
  print_row("pipelined engine us/add (floor: SQLite us/row)", engine, sqlite, engine / sqlite,
            "<= 3", engine / sqlite <= 3.0);
  const double piped = figure("pipelined_per_s");
  print_row("pipelined, acknowledged /s (floor: target)", piped, 30000.0, piped / 30000.0, ">= 1",
            piped >= 30000.0);
  const double p99 = figure("propagation_p99_ms");
  const double fan = figure("fan_out_p99_ms");
  const double flush_idle_ms = figure("flush_idle_p99_us") / 1e3;
  const double prop_floor = fan > 0 && flush_idle_ms > 0 ? flush_idle_ms + 1.5 * fan : -1.0;
  print_row("propagation p99 ms (floor: flush p99 + 1.5 fan-out p99)", p99, prop_floor,
            p99 / prop_floor, "<= 1", p99 <= prop_floor);
  std::printf(
      "(the flush in that floor is the one after 5 ms idle: the submissions are 5 ms "
      "apart; fan-out p99 %.2f ms)\n",
      fan);
  std::ifstream load("/proc/loadavg");
  std::string avg;
  std::getline(load, avg);
  std::printf("load average at the end: %s\n", avg.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (!take_options(argc, argv)) {
    std::fprintf(stderr,
                 "store_bench: --domain takes 0..232, --participant-profile and --qos-file a "
                 "value\n");
    return 2;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  print_summary();
  return 0;
}
