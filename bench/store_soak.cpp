// store_soak: a long soak of the corrections store (issue 13). Starts a real
// corrections_store process, pushes --count additions through it over DDS from
// --clients StoreClients with --in-flight add_async submissions each, and prints at
// every 100,000 acknowledged: the throughput of that stretch and the store's VmRSS.
// At the end: `stats` and `list --limit 20` latency (median of --runs runs of the CLI
// on the file, process start included) and a floor measured in the same run: plain
// SQLite inserts of rows of the same size in transactions of the store's average
// batch size (WAL, synchronous=FULL, same folder). Not run by ctest.
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/child_process.hpp"
#include "store_floors.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct SoakOptions {
  std::uint64_t count = 1'000'000;
  int clients = 4;
  std::size_t in_flight = 500;
  int runs = 5;
  std::uint64_t step = 100'000;
  std::string dir;
  int domain = 0;
  std::string participant_profile = cdemo::dds::kLoopbackParticipantProfile;
  std::string qos_file;  // empty: the installed or built-in profiles
  bool keep = false;
};

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// VmRSS of `pid` in bytes (0 if unreadable).
std::uint64_t rss_bytes(int pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  }
  return 0;
}

cdemo::core::ObservedState random_state(std::mt19937_64& rng) {
  cdemo::core::DecisionConfig config;
  std::uniform_real_distribution<float> d(0.0F, 4.0F);
  auto s = cdemo::core::make_open_state(config, 0.3F, 2.0F);
  for (auto& x : s.slot_dist) x = d(rng);
  s.time_ns = 1;
  return s;
}

// One submitter: keeps `in_flight` additions pending until it has sent `quota`.
void submit_all(cdemo::store_client::StoreClient& client, std::uint64_t quota,
                std::size_t in_flight, std::uint32_t seed, std::atomic<std::uint64_t>& sent) {
  std::mt19937_64 rng(seed);
  for (std::uint64_t i = 0; i < quota;) {
    if (client.pending() >= in_flight) {
      std::this_thread::sleep_for(1ms);
      continue;
    }
    client.add_async(cdemo::core::DecisionPoint::kAction, random_state(rng),
                     cdemo::bench::taught_choice(i), seed, "soak");
    ++i;
    sent.fetch_add(1);
  }
}

// Runs the CLI once and returns its wall time in ms (the exit status must be 0).
double time_cli(const std::string& db, const std::vector<std::string>& args) {
  std::vector<std::string> argv{CDEMO_STORE_BINARY, "--db", db, "--log-level", "warn"};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto start = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::vector<char*> raw;
    for (auto& a : argv) raw.push_back(a.data());
    raw.push_back(nullptr);
    execv(raw[0], raw.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  const double ms = seconds_since(start) * 1e3;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("corrections_store " + args.front() + " failed");
  }
  return ms;
}

double median_ms(const std::string& db, const std::vector<std::string>& args, int runs) {
  std::vector<double> times;
  for (int i = 0; i < runs; ++i) times.push_back(time_cli(db, args));
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

// The store's own figure, from its exit log: submissions per transaction.
double batch_size_from_log(const std::string& log) {
  std::smatch m;
  static const std::regex per(R"(([0-9.]+) per transaction)");
  return std::regex_search(log, m, per) ? std::stod(m[1]) : 1.0;
}

int run(const SoakOptions& o) {
  const fs::path dir = fs::path(o.dir.empty() ? fs::temp_directory_path().string() : o.dir) /
                       ("cdemo_store_soak_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string db = (dir / "soak.db").string();
  const int domain = o.domain != 0 ? o.domain : 20 + static_cast<int>((getpid() + 57) % 200);
  // The store and this process join DDS the same way (so the soak can use the LAN
  // profile or another QoS file).
  std::vector<std::string> store_args{"--db",
                                      db,
                                      "--domain",
                                      std::to_string(domain),
                                      "--log-level",
                                      "info",
                                      "--participant-profile",
                                      o.participant_profile};
  if (!o.qos_file.empty()) store_args.insert(store_args.end(), {"--qos-file", o.qos_file});
  cdemo::util::ChildProcess store(CDEMO_STORE_BINARY, store_args, (dir / "store").string());
  cdemo::dds::DdsOptions dds;
  dds.domain_id = domain;
  dds.participant_profile = o.participant_profile;
  dds.qos_file = o.qos_file;
  cdemo::dds::Participant participant(dds, "store_soak");
  cdemo::store_client::ClientOptions client_options;
  client_options.retry_interval = 5s;  // a slow reply is not a lost one
  client_options.max_retry_interval = 20s;
  std::vector<std::unique_ptr<cdemo::store_client::StoreClient>> clients;
  for (int c = 0; c < o.clients; ++c) {
    clients.push_back(std::make_unique<cdemo::store_client::StoreClient>(
        participant, static_cast<std::uint32_t>(100 + c), cdemo::core::DecisionConfig{},
        client_options));
    if (!clients.back()->wait_for_store(20s)) throw std::runtime_error("store not reachable");
  }
  std::printf("store_soak: %llu additions, %d clients x %zu in flight, database %s, pid %d\n",
              static_cast<unsigned long long>(o.count), o.clients, o.in_flight, db.c_str(),
              store.pid());
  const std::uint64_t rss_start = rss_bytes(store.pid());
  std::printf("%10s %10s %12s %14s\n", "stored", "acks/s", "store RSS MB", "RSS B/corr");
  std::atomic<std::uint64_t> sent{0};
  std::vector<std::thread> threads;
  for (int c = 0; c < o.clients; ++c) {
    const std::uint64_t quota = o.count / static_cast<std::uint64_t>(o.clients) +
                                (static_cast<std::uint64_t>(c) < o.count % o.clients ? 1 : 0);
    threads.emplace_back(submit_all, std::ref(*clients[static_cast<std::size_t>(c)]), quota,
                         o.in_flight, static_cast<std::uint32_t>(100 + c), std::ref(sent));
  }
  auto acked = [&] {
    std::uint64_t pending = 0;
    for (const auto& c : clients) pending += c->pending();
    return sent.load() - std::min<std::uint64_t>(sent.load(), pending);
  };
  std::vector<double> rates;
  std::uint64_t rss_first = 0;
  std::uint64_t rss_last = 0;
  auto mark = Clock::now();
  for (std::uint64_t next = o.step; next <= o.count; next += o.step) {
    while (acked() < next) std::this_thread::sleep_for(20ms);
    const double rate = static_cast<double>(o.step) / seconds_since(mark);
    mark = Clock::now();
    const auto rss = rss_bytes(store.pid());
    if (rss_first == 0) rss_first = rss;
    rss_last = rss;
    rates.push_back(rate);
    std::printf("%10llu %10.0f %12.1f %14.0f\n", static_cast<unsigned long long>(next), rate,
                static_cast<double>(rss) / 1e6,
                static_cast<double>(rss - std::min(rss, rss_start)) / static_cast<double>(next));
    std::fflush(stdout);
  }
  for (auto& t : threads) t.join();
  for (auto& c : clients) c->wait_idle(120s);
  clients.clear();
  const double stats_ms = median_ms(db, {"stats"}, o.runs);
  const double list_ms = median_ms(db, {"list", "--limit", "20"}, o.runs);
  const int stopped = store.stop(SIGTERM, 60s);
  const double batch = batch_size_from_log(store.stderr_text() + store.stdout_text());
  const auto batch_rows = static_cast<std::size_t>(std::max(1.0, batch + 0.5));
  const double floor = cdemo::bench::sqlite_floor_per_s(
      dir / "floor.db", std::min<std::uint64_t>(o.count, 200'000), batch_rows);
  const double growth = rates.size() > 1
                            ? static_cast<double>(rss_last - std::min(rss_last, rss_first)) /
                                  static_cast<double>(o.count - o.step)
                            : 0.0;
  std::printf("stats: %.1f ms, list --limit 20: %.1f ms (median of %d, process start included)\n",
              stats_ms, list_ms, o.runs);
  std::printf("throughput at %llu / at %llu: %.2f (target >= 0.80)\n",
              static_cast<unsigned long long>(o.count), static_cast<unsigned long long>(o.step),
              rates.back() / rates.front());
  std::printf("RSS growth from %llu to %llu: %.0f B per correction (target < 400)\n",
              static_cast<unsigned long long>(o.step), static_cast<unsigned long long>(o.count),
              growth);
  std::printf(
      "floor: plain SQLite %.0f rows/s in transactions of %zu (the store's average batch); "
      "store at the end / floor = %.2f\n",
      floor, batch_rows, rates.back() / floor);
  std::printf("store exit status %d; files in %s\n", stopped, dir.c_str());
  if (!o.keep) fs::remove_all(dir);
  return stopped == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"store_soak: a million corrections through a running corrections_store"};
  SoakOptions o;
  app.add_option("--count", o.count, "additions in all")->capture_default_str();
  app.add_option("--clients", o.clients, "StoreClients")->capture_default_str();
  app.add_option("--in-flight", o.in_flight, "add_async submissions pending per client")
      ->capture_default_str();
  app.add_option("--step", o.step, "print a row every this many")->capture_default_str();
  app.add_option("--runs", o.runs, "runs of stats and list for the median")->capture_default_str();
  app.add_option("--dir", o.dir, "where the database goes (default $TMPDIR)");
  app.add_option("--domain", o.domain, "DDS domain (default from the pid)");
  app.add_option(
         "--participant-profile", o.participant_profile,
         "participant profile of the store and the clients (cdemo_loopback, cdemo_lan, ...)")
      ->capture_default_str();
  app.add_option("--qos-file", o.qos_file, "Fast DDS XML profiles file for both")
      ->check(CLI::ExistingFile);
  app.add_flag("--keep", o.keep, "keep the database and the store's log");
  CLI11_PARSE(app, argc, argv);
  if (o.clients < 1 || o.step == 0 || o.count < o.step || o.runs < 1) {
    std::fprintf(stderr, "store_soak: need --clients >= 1, --runs >= 1, --count >= --step > 0\n");
    return 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "store_soak: %s\n", e.what());
    return 1;
  }
}
