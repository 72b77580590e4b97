// The corrections store on etcd through a real gateway (issue 23's speed points): a
// `corrections_store --backend etcd` process in front of a loopback etcd cluster that
// this bench starts (3 members), DDS clients in this process and robot processes
// (store_bench_robot, which follows the live set as robots do). Each figure is
// printed beside its floor, measured in the same run on the same cluster:
//  - one waiting submitter (StoreClient::add) against raw Txns of one addition (the
//    same keys, compares and value sizes as the engine's, from the same client
//    library, etcd::Client), target >= 0.7x;
//  - pipelined submissions (add_async, --in-flight at once) against raw Txns of 40
//    additions (the engine's group) back to back, target >= 0.5x;
//  - propagation from a submission to its arrival in 10 robots' live sets, against
//    the raw Txn p99 plus 1.5x the p99 of a raw DDS fan-out to the same robots (the
//    corrections type and QoS on a topic of its own), target <= 1x;
//  - with --fill N (1000000 for the figure; takes minutes): N corrections
//    committed through the engine, the backend's bytes per correction (etcd's dbSize,
//    before and after compaction + defrag), the gateway's opening time and memory,
//    `corrections_store stats` wall time, and a robot's catch-up from revision 0
//    against a raw range read of the same version keys.
// The floors of the rate figures are taken in two halves around the gateway's run,
// so that neither side gets the quieter part of a noisy machine.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/store/etcd_local_cluster.hpp"
#include "cdemo/store/etcd_store.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/child_process.hpp"
#include "cdemo/util/signals.hpp"
#include "cdemo/util/statistics.hpp"
#include "store_bench_topics.hpp"
#include "store_etcd_floors.hpp"
#include "store_floors.hpp"

namespace {

namespace fs = std::filesystem;
namespace etcd = cdemo::store::etcd;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using cdemo::util::percentile;

struct Settings {
  int members = 3;
  int single = 400;
  int rounds = 5;
  int in_flight = 2000;
  int batched = 100;
  int propagation = 400;
  int robots = 10;
  int fill = 0;
  bool skip_speed = false;
  bool check = false;
  int domain = -1;
  std::string profile = cdemo::dds::kLoopbackParticipantProfile;
  std::string qos_file;
  bool keep = false;
};

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string text;
  std::getline(in, text);
  return text;
}

// A folder of its own under $TMPDIR, removed at the end unless --keep.
class WorkDir {
 public:
  explicit WorkDir(bool keep) : keep_(keep) {
    std::string pattern = (fs::temp_directory_path() / "cdemo_etcd_gw_bench_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~WorkDir() {
    std::error_code ignored;
    if (!keep_) fs::remove_all(path_, ignored);
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  bool keep_;
  fs::path path_;
};

class Bench {
 public:
  Bench(const Settings& s, const fs::path& dir, etcd::LocalCluster& cluster)
      : s_(s), dir_(dir), cluster_(cluster) {
    domain_ = s.domain >= 0 ? s.domain : 20 + static_cast<int>((getpid() + 57) % 200);
    etcd::ClientOptions options;
    options.endpoints = cluster.endpoints();
    auto raw = etcd::Client::connect(options);
    if (!raw) throw std::runtime_error("etcd client: " + raw.error().message);
    raw_ = std::move(raw).value();
    // Compaction and defragmentation of a million-correction backend take longer
    // than the 5 s deadline of an ordinary call (seen: compaction "Deadline Exceeded").
    options.call_timeout = 600s;
    auto maintenance = etcd::Client::connect(options);
    if (!maintenance) throw std::runtime_error("etcd client: " + maintenance.error().message);
    maintenance_ = std::move(maintenance).value();
  }
  std::vector<std::string> dds_args() const {
    std::vector<std::string> a{"--domain", std::to_string(domain_), "--participant-profile",
                               s_.profile};
    if (!s_.qos_file.empty()) a.insert(a.end(), {"--qos-file", s_.qos_file});
    return a;
  }
  cdemo::dds::DdsOptions dds_options() const {
    cdemo::dds::DdsOptions o;
    o.domain_id = domain_;
    o.participant_profile = s_.profile;
    o.qos_file = s_.qos_file;
    return o;
  }
  void speed();
  void fill();
  std::map<std::string, double> figures;

 private:
  void warm_up(cdemo::store_client::StoreClient& client);
  void propagation(cdemo::dds::Participant& participant, cdemo::store_client::StoreClient& client);
  void single(cdemo::store_client::StoreClient& client);
  void pipelined(cdemo::store_client::StoreClient& client, const std::string& name);
  void robot_catch_up(std::uint64_t revision, const std::string& prefix);
  double run_subcommand(const std::string& subcommand, const std::string& prefix, bool print);
  std::unique_ptr<cdemo::util::ChildProcess> start_gateway(const std::string& name,
                                                           const std::string& prefix);
  std::vector<std::string> etcd_args(const std::string& prefix) const {
    return {"--backend",     "etcd", "--etcd-endpoints", cluster_.endpoints_text(),
            "--etcd-prefix", prefix};
  }

  const Settings& s_;
  fs::path dir_;
  etcd::LocalCluster& cluster_;
  int domain_ = 0;
  std::unique_ptr<etcd::Client> raw_;
  std::unique_ptr<etcd::Client> maintenance_;
  std::unique_ptr<cdemo::bench::RawEtcdTxns> raw_txns_;
  std::mt19937_64 rng_{11};
  std::uint64_t submitted_ = 0;
};

cdemo::core::ObservedState random_state(std::mt19937_64& rng) {
  const cdemo::core::DecisionConfig config;
  std::uniform_real_distribution<float> d(0.0F, 4.0F);
  auto s = cdemo::core::make_open_state(config, 0.3F, 2.0F);
  for (auto& x : s.slot_dist) x = d(rng);
  s.time_ns = Clock::now().time_since_epoch().count();
  return s;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A process's resident and peak resident memory (MiB) from /proc.
std::pair<double, double> rss_mib(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  double rss = -1;
  double peak = -1;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string name;
    double kib = 0;
    fields >> name >> kib;
    if (name == "VmRSS:") rss = kib / 1024;
    if (name == "VmHWM:") peak = kib / 1024;
  }
  return {rss, peak};
}

// A gateway on `prefix`, serving this run's domain, once its log says it serves
// (its opening loads the store's log from etcd); the per-writer rate limit lifted,
// as store_bench does: this measures the store, not its flood guard.
std::unique_ptr<cdemo::util::ChildProcess> Bench::start_gateway(const std::string& name,
                                                                const std::string& prefix) {
  std::vector<std::string> args{"--log-level", "info", "--max-rate", "1000000"};
  const auto etcd_options = etcd_args(prefix);
  args.insert(args.end(), etcd_options.begin(), etcd_options.end());
  const auto dds = dds_args();
  args.insert(args.end(), dds.begin(), dds.end());
  const auto start = Clock::now();
  auto gateway =
      std::make_unique<cdemo::util::ChildProcess>(CDEMO_STORE_BINARY, args, (dir_ / name).string());
  while (read_text(dir_ / (name + ".err")).find("serving on DDS domain") == std::string::npos) {
    if (!gateway->running() || seconds_since(start) > 600)
      throw std::runtime_error("the gateway did not come up: " + gateway->stderr_text());
    std::this_thread::sleep_for(5ms);
  }
  figures[name + "_open_s"] = seconds_since(start);
  return gateway;
}

// 50 submissions through the gateway (its first commits create the store's keys,
// whose sizes the raw Txns then copy) and 50 raw Txns.
void Bench::warm_up(cdemo::store_client::StoreClient& client) {
  for (int i = 0; i < 50; ++i) {
    const auto outcome = client.add(cdemo::core::DecisionPoint::kAction, random_state(rng_),
                                    cdemo::bench::taught_choice(++submitted_), 1, "bench", 10s);
    if (!outcome.accepted()) throw std::runtime_error("warm-up submission not accepted");
  }
  const auto shape = cdemo::bench::etcd_key_shape(*raw_, "/bench/gw/");
  std::printf("engine values: head %zu B, version %zu B, history %zu B, request %zu B\n",
              shape.head, shape.version, shape.history, shape.request);
  raw_txns_ = std::make_unique<cdemo::bench::RawEtcdTxns>(*raw_, "/bench/raw/", shape);
  std::vector<double> ignored;
  (void)raw_txns_->run(50, 1, ignored);
}

// Delays (ms) from the robots' files of nanoseconds.
std::vector<double> read_delays_ms(const fs::path& dir, int robots, const std::string& suffix) {
  std::vector<double> delays_ms;
  for (int r = 0; r < robots; ++r) {
    std::ifstream in(dir / ("robot" + std::to_string(r) + suffix));
    long long ns = 0;
    while (in >> ns) delays_ms.push_back(static_cast<double>(ns) / 1e6);
  }
  return delays_ms;
}

std::vector<std::unique_ptr<cdemo::util::ChildProcess>> start_robots(
    const fs::path& dir, int robots, const std::vector<std::string>& dds) {
  std::vector<std::unique_ptr<cdemo::util::ChildProcess>> started;
  for (int r = 0; r < robots; ++r) {
    auto args = dds;
    const auto out = dir / ("robot" + std::to_string(r));
    args.insert(args.end(), {"--robot-id", std::to_string(r + 1), "--out", out.string()});
    started.push_back(
        std::make_unique<cdemo::util::ChildProcess>(CDEMO_STORE_BENCH_ROBOT, args, out.string()));
  }
  for (int r = 0; r < robots; ++r) {
    const auto ready = dir / ("robot" + std::to_string(r) + ".ready");
    for (int i = 0; i < 1000 && !fs::exists(ready); ++i) std::this_thread::sleep_for(10ms);
    if (!fs::exists(ready)) throw std::runtime_error("robot " + std::to_string(r) + " not ready");
  }
  return started;
}

// `propagation` submissions through the gateway, 5 ms apart (a busy teaching session,
// far above human pace), timed from submission to each robot's live set; beside each,
// the floors: a raw DDS sample from this process to the robots and a raw one-addition
// Txn (its p99 is the etcd share of the floor).
void Bench::propagation(cdemo::dds::Participant& participant,
                        cdemo::store_client::StoreClient& client) {
  const auto robots = start_robots(dir_, s_.robots, dds_args());
  cdemo::dds::Writer<cdemo::msg::CorrectionPubSubType> fan_out(
      participant, cdemo::bench::kFanOutTopic, cdemo::dds::kCorrectionsWriterProfile);
  for (int i = 0; i < 1000 && fan_out.matched() < s_.robots; ++i) std::this_thread::sleep_for(10ms);
  std::this_thread::sleep_for(1500ms);  // discovery of every robot's readers both ways
  // Interleaved, so that the floors and the figure see the same moments of a noisy
  // machine: a raw sample to the robots, a raw Txn, a submission, each 5 ms apart.
  int raw_sent = 0;
  int sent = 0;
  std::vector<double> txn_ms;
  for (int i = 0; i < s_.propagation; ++i) {
    cdemo::core::Correction c;  // a sample the size of the store's, sent now
    c.id = static_cast<std::uint64_t>(i + 1);
    c.state = random_state(rng_);
    if (fan_out.write(cdemo::dds::to_msg(c))) ++raw_sent;
    (void)raw_txns_->run(1, 1, txn_ms, 5000us);
    std::this_thread::sleep_for(5ms);
    const auto outcome = client.add(cdemo::core::DecisionPoint::kAction, random_state(rng_),
                                    cdemo::bench::taught_choice(++submitted_), 1, "bench", 10s);
    if (outcome.accepted()) ++sent;
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(500ms);
  for (const auto& robot : robots) (void)robot->stop(SIGTERM, 10s);
  const auto delays = read_delays_ms(dir_, s_.robots, "");
  const auto raw = read_delays_ms(dir_, s_.robots, ".raw");
  figures["prop_p50_ms"] = percentile(delays, 0.50);
  figures["prop_p99_ms"] = percentile(delays, 0.99);
  figures["prop_max_ms"] = percentile(delays, 1.0);
  figures["prop_arrivals"] = static_cast<double>(delays.size());
  figures["prop_expected"] = static_cast<double>(sent) * s_.robots;
  figures["fan_p50_ms"] = percentile(raw, 0.50);
  figures["fan_p99_ms"] = percentile(raw, 0.99);
  figures["fan_arrivals"] = static_cast<double>(raw.size());
  figures["fan_expected"] = static_cast<double>(raw_sent) * s_.robots;
  figures["paced_txn_p50_ms"] = percentile(txn_ms, 0.50);
  figures["paced_txn_p99_ms"] = percentile(txn_ms, 0.99);
}

// One submitter that waits for every reply, between two halves of raw one-addition
// Txns back to back.
void Bench::single(cdemo::store_client::StoreClient& client) {
  std::vector<double> raw_ms;
  std::vector<double> gateway_ms;
  const double raw_a = raw_txns_->run(s_.single / 2, 1, raw_ms);
  const auto start = Clock::now();
  for (int i = 0; i < s_.single; ++i) {
    const auto t0 = Clock::now();
    const auto outcome = client.add(cdemo::core::DecisionPoint::kAction, random_state(rng_),
                                    cdemo::bench::taught_choice(++submitted_), 1, "bench", 10s);
    gateway_ms.push_back(seconds_since(t0) * 1e3);
    if (!outcome.accepted()) throw std::runtime_error("a waiting submission was not accepted");
  }
  figures["single_per_s"] = s_.single / seconds_since(start);
  const double raw_b = raw_txns_->run(s_.single - s_.single / 2, 1, raw_ms);
  figures["raw_single_per_s"] = 2.0 / (1.0 / raw_a + 1.0 / raw_b);
  figures["single_p50_ms"] = percentile(gateway_ms, 0.50);
  figures["single_p99_ms"] = percentile(gateway_ms, 0.99);
  figures["raw_single_p50_ms"] = percentile(raw_ms, 0.50);
  figures["raw_single_p99_ms"] = percentile(raw_ms, 0.99);
}

// One client that does not wait: --in-flight add_async submissions at once, --rounds
// times, as a robot sends its corrections; between two halves of raw Txns of 40
// additions (the engine's most requests per Txn) back to back.
void Bench::pipelined(cdemo::store_client::StoreClient& client, const std::string& name) {
  constexpr int kGroup = 40;
  std::vector<double> raw_ms;
  const double raw_a = raw_txns_->run(s_.batched / 2, kGroup, raw_ms);
  const auto start = Clock::now();
  for (int round = 0; round < s_.rounds; ++round) {
    for (int i = 0; i < s_.in_flight; ++i) {
      client.add_async(cdemo::core::DecisionPoint::kAction, random_state(rng_),
                       cdemo::bench::taught_choice(++submitted_), 1, "bench");
    }
    if (!client.wait_idle(120s))
      throw std::runtime_error("pipelined submissions not acknowledged within 120 s");
  }
  figures[name + "_per_s"] = static_cast<double>(s_.rounds) * s_.in_flight / seconds_since(start);
  const double raw_b = raw_txns_->run(s_.batched - s_.batched / 2, kGroup, raw_ms);
  figures["raw_" + name + "_per_s"] = 2.0 / (1.0 / raw_a + 1.0 / raw_b);
  figures["raw_" + name + "_p50_ms"] = percentile(raw_ms, 0.50);
}

// A figure from a log line ("12.5 per transaction").
double from_log(const std::string& log, const std::string& before_unit) {
  const auto at = log.rfind(before_unit);
  if (at == std::string::npos) return -1;
  const auto from = log.find_last_of(" (", at - 1);
  return std::atof(log.substr(from + 1, at - from - 1).c_str());
}

void Bench::speed() {
  auto gateway = start_gateway("gateway", "/bench/gw/");
  {
    cdemo::dds::Participant participant(dds_options(), "store_etcd_gateway_bench");
    cdemo::store_client::StoreClient client(participant, 77, cdemo::core::DecisionConfig{});
    if (!client.wait_for_store(20s)) throw std::runtime_error("the gateway is not reachable");
    warm_up(client);
    std::printf("warm-up done; propagation to %d robots...\n", s_.robots);
    std::fflush(stdout);
    propagation(participant, client);
    single(client);
    std::printf("single done; pipelined...\n");
    std::fflush(stdout);
    pipelined(client, "pipelined");
    // The same with a client that resends an unanswered submission after 5 s instead
    // of 200 ms: 2,000 in flight take longer than 200 ms on etcd, so the default
    // client sends most of them twice (the gateway answers the repeats as duplicates).
    cdemo::store_client::ClientOptions patient;
    patient.retry_interval = patient.max_retry_interval = 5s;
    cdemo::store_client::StoreClient patient_client(participant, 78, cdemo::core::DecisionConfig{},
                                                    patient);
    if (!patient_client.wait_for_store(20s))
      throw std::runtime_error("the gateway is not reachable");
    pipelined(patient_client, "patient");
  }
  (void)gateway->stop(SIGTERM, 20s);
  const auto log = gateway->stderr_text();
  figures["gateway_batch"] = from_log(log, " per transaction");
  figures["gateway_submissions"] = from_log(log, " submissions (");
  figures["gateway_committed"] = from_log(log, " committed) in");
  figures["gateway_commit_us"] = from_log(log, " us in each commit");
  figures["gateway_reply_us"] = from_log(log, " us replying");
}

// Compacts at the current etcd revision, then defragments every member; the times
// go into `figures` under `name`_compact_s and `name`_defrag_s.
void compact_and_defrag(etcd::Client& client, std::map<std::string, double>& figures,
                        const std::string& name) {
  const auto now = client.range("x");
  auto start = Clock::now();
  if (auto c = client.compact(now.header_revision); !c)
    throw std::runtime_error("compaction: " + c.error().message);
  figures[name + "_compact_s"] = seconds_since(start);
  start = Clock::now();
  if (auto d = client.defragment_all(); !d)
    throw std::runtime_error("defragmentation: " + d.error().message);
  figures[name + "_defrag_s"] = seconds_since(start);
}

// `count` additions committed through the engine in this process, 200 per commit
// (the engine makes Txns of 40 of them), as a gateway's group commit would; the
// store's revision at the end.
std::uint64_t fill_through_engine(const std::vector<std::string>& endpoints,
                                  const std::string& prefix, int count,
                                  std::map<std::string, double>& figures) {
  cdemo::store::EtcdStoreOptions options;
  options.client.endpoints = endpoints;
  options.prefix = prefix;
  auto opened = cdemo::store::EtcdStore::open(options);
  if (!opened) throw std::runtime_error("open the engine: " + opened.error().message);
  auto& engine = *opened.value();
  std::mt19937_64 rng(23);
  std::uint64_t request = 0;
  const auto start = Clock::now();
  auto last_report = start;
  for (int done = 0; done < count && !cdemo::util::StopSignal::requested();) {
    std::vector<cdemo::store::ChangeRequest> batch;
    for (int i = 0; i < 200 && done + i < count; ++i) {
      cdemo::store::ChangeRequest r;
      r.client_id = 9;
      r.incarnation = 99;
      r.request_id = ++request;
      r.op = cdemo::store::ChangeOp::kAdd;
      r.point = cdemo::core::DecisionPoint::kAction;
      r.state = random_state(rng);
      r.choice = cdemo::bench::taught_choice(request);
      r.author_robot = 1 + request % 10;
      r.teacher = "bench";
      batch.push_back(std::move(r));
    }
    for (const auto& outcome : engine.commit(batch)) {
      if (outcome.status != cdemo::store::ChangeOutcome::Status::kCommitted)
        throw std::runtime_error("fill: an addition not committed: " + outcome.reason);
    }
    done += static_cast<int>(batch.size());
    if (seconds_since(last_report) > 30 || done == count) {
      std::printf("  filled %d of %d (%.0f/s), load %s\n", done, count, done / seconds_since(start),
                  load_average().c_str());
      std::fflush(stdout);
      last_report = Clock::now();
    }
  }
  if (cdemo::util::StopSignal::requested()) throw std::runtime_error("stopped by a signal");
  figures["fill_per_s"] = count / seconds_since(start);
  figures["fill_engine_rss_mib"] = rss_mib(getpid()).first;
  return engine.revision();
}

// A robot's live set (what robot_agent follows, no cache) catching up from revision
// 0 through the gateway; beside it, a raw range read of the same version keys in
// pages of the catch-up's size (1000).
void Bench::robot_catch_up(std::uint64_t revision, const std::string& prefix) {
  const double rss_before = rss_mib(getpid()).first;
  cdemo::dds::Participant participant(dds_options(), "catch_up_robot");
  const auto start = Clock::now();
  cdemo::store_client::LiveCorrectionSet live(participant, 4321, cdemo::core::DecisionConfig{}, "");
  auto last_report = start;
  while (!live.wait_for_revision(revision, 1s)) {
    if (cdemo::util::StopSignal::requested() || seconds_since(start) > 3600)
      throw std::runtime_error("catch-up stopped at revision " + std::to_string(live.revision()));
    if (seconds_since(last_report) > 30) {
      std::printf("  catch-up at revision %llu of %llu\n",
                  static_cast<unsigned long long>(live.revision()),
                  static_cast<unsigned long long>(revision));
      std::fflush(stdout);
      last_report = Clock::now();
    }
  }
  figures["catch_up_s"] = seconds_since(start);
  figures["catch_up_live"] = static_cast<double>(live.size());
  // What the robot's side holds: this process's growth with the live set full.
  figures["catch_up_robot_mib"] = rss_mib(getpid()).first - rss_before;
  double raw_s = 0;
  const auto keys = cdemo::bench::raw_log_read(*raw_, prefix, revision, 1000, raw_s);
  figures["raw_range_s"] = raw_s;
  figures["raw_range_keys"] = static_cast<double>(keys);
}

// Runs `corrections_store <subcommand>` on the store under `prefix` and returns its
// wall time (s); throws if it fails.
double Bench::run_subcommand(const std::string& subcommand, const std::string& prefix, bool print) {
  auto args = etcd_args(prefix);
  args.insert(args.begin(), subcommand);
  const auto start = Clock::now();
  cdemo::util::ChildProcess process(CDEMO_STORE_BINARY, args, (dir_ / subcommand).string());
  const int exit_status = process.wait(3600s);
  const double seconds = seconds_since(start);
  if (exit_status != 0) {
    throw std::runtime_error("corrections_store " + subcommand + " failed (" +
                             std::to_string(exit_status) + "): " + process.stderr_text());
  }
  std::printf("corrections_store %s: %.2f s\n%s", subcommand.c_str(), seconds,
              print ? process.stdout_text().c_str() : "");
  return seconds;
}

void Bench::fill() {
  const std::string prefix = "/bench/fill/";
  compact_and_defrag(*maintenance_, figures, "empty");
  const auto before = cdemo::bench::largest_backend_bytes(*maintenance_);
  const auto revision = fill_through_engine(cluster_.endpoints(), prefix, s_.fill, figures);
  const auto filled = cdemo::bench::largest_backend_bytes(*maintenance_);
  compact_and_defrag(*maintenance_, figures, "filled");
  const auto defragmented = cdemo::bench::largest_backend_bytes(*maintenance_);
  figures["fill_bytes_per"] = static_cast<double>(filled - before) / s_.fill;
  figures["fill_bytes_per_defrag"] = static_cast<double>(defragmented - before) / s_.fill;
  figures["fill_db_mib"] = static_cast<double>(defragmented) / (1 << 20);
  std::printf("filled; starting a gateway on %llu revisions...\n",
              static_cast<unsigned long long>(revision));
  std::fflush(stdout);
  auto gateway = start_gateway("fill_gateway", prefix);
  figures["fill_gateway_rss_mib"] = rss_mib(gateway->pid()).first;
  // `corrections_store stats` (and with --check, `check`) against the cluster: a
  // process that opens the store (loads its log) and prints the counts.
  figures["stats_s"] = run_subcommand("stats", prefix, true);
  if (s_.check) figures["check_s"] = run_subcommand("check", prefix, false);
  robot_catch_up(revision, prefix);
  const auto [rss, peak] = rss_mib(gateway->pid());
  figures["fill_gateway_rss_after_mib"] = rss;
  figures["fill_gateway_peak_mib"] = peak;
  figures["fill_revision"] = static_cast<double>(revision);
}

double figure(const std::map<std::string, double>& f, const char* name) {
  const auto it = f.find(name);
  return it == f.end() ? -1.0 : it->second;
}

// One row of the summary; false when a target is not met.
bool print_row(const char* what, double value, double floor, double ratio, const char* target,
               bool met) {
  std::printf("%-64s %10.2f %10.2f %7.2f  %-7s %s\n", what, value, floor, ratio, target,
              met ? "met" : "NOT met");
  return met;
}

void print_speed(const std::map<std::string, double>& f, int robots) {
  std::printf("\n%-64s %10s %10s %7s  %-7s\n", "figure", "value", "floor", "ratio", "target");
  const double one = figure(f, "single_per_s");
  const double raw_one = figure(f, "raw_single_per_s");
  print_row("1 waiting submitter, /s (floor: raw 1-add Txn)", one, raw_one, one / raw_one, ">= 0.7",
            one / raw_one >= 0.7);
  const double piped = figure(f, "pipelined_per_s");
  const double raw_batched = figure(f, "raw_pipelined_per_s");
  print_row("pipelined, acknowledged /s (floor: raw 40-add Txns)", piped, raw_batched,
            piped / raw_batched, ">= 0.5", piped / raw_batched >= 0.5);
  const double patient = figure(f, "patient_per_s");
  const double raw_patient = figure(f, "raw_patient_per_s");
  print_row("pipelined, client resending after 5 s (same floor)", patient, raw_patient,
            patient / raw_patient, ">= 0.5", patient / raw_patient >= 0.5);
  const double p99 = figure(f, "prop_p99_ms");
  const double txn_p99 = figure(f, "paced_txn_p99_ms");
  const double fan_p99 = figure(f, "fan_p99_ms");
  const double floor = txn_p99 + 1.5 * fan_p99;
  const std::string what = "propagation p99 to " + std::to_string(robots) +
                           " robots, ms (floor: Txn p99 + 1.5 fan-out p99)";
  print_row(what.c_str(), p99, floor, p99 / floor, "<= 1", p99 <= floor);
  std::printf(
      "single: gateway p50 %.2f ms p99 %.2f ms; raw Txn p50 %.2f ms p99 %.2f ms\n"
      "pipelined: raw 40-add Txn p50 %.2f ms; the gateway's log, whole run: %.0f submissions "
      "for %.0f committed, %.1f submissions per transaction, %.0f us in each commit and %.0f us "
      "replying\n"
      "propagation: p50 %.2f ms, max %.2f ms, %.0f of %.0f arrivals; raw fan-out p50 %.2f ms p99 "
      "%.2f ms (%.0f of %.0f); raw Txn 5 ms apart p50 %.2f ms p99 %.2f ms\n",
      figure(f, "single_p50_ms"), figure(f, "single_p99_ms"), figure(f, "raw_single_p50_ms"),
      figure(f, "raw_single_p99_ms"), figure(f, "raw_pipelined_p50_ms"),
      figure(f, "gateway_submissions"), figure(f, "gateway_committed"), figure(f, "gateway_batch"),
      figure(f, "gateway_commit_us"), figure(f, "gateway_reply_us"), figure(f, "prop_p50_ms"),
      figure(f, "prop_max_ms"), figure(f, "prop_arrivals"), figure(f, "prop_expected"),
      figure(f, "fan_p50_ms"), fan_p99, figure(f, "fan_arrivals"), figure(f, "fan_expected"),
      figure(f, "paced_txn_p50_ms"), txn_p99);
  std::printf("gateway opening (empty store) %.2f s\n", figure(f, "gateway_open_s"));
}

void print_fill(const std::map<std::string, double>& f, int count) {
  std::printf("\n%d corrections on etcd (filled through the engine at %.0f/s)\n", count,
              figure(f, "fill_per_s"));
  const double per = figure(f, "fill_bytes_per_defrag");
  print_row("backend bytes/correction after compact+defrag (floor: 1 KB)", per, 1000, per / 1000,
            "<= 1", per <= 1000);
  std::printf(
      "backend bytes/correction before compaction %.0f; largest member's backend %.1f MiB\n"
      "gateway opening %.2f s, RSS %.0f MiB after opening, %.0f MiB after the catch-up (peak "
      "%.0f MiB); the filling engine's process %.0f MiB\n"
      "corrections_store stats: %.2f s wall; check: %.2f s (-1: not run, --check)\n"
      "compaction of the filled cluster %.1f s, defragmentation of its members %.1f s\n",
      figure(f, "fill_bytes_per"), figure(f, "fill_db_mib"), figure(f, "fill_gateway_open_s"),
      figure(f, "fill_gateway_rss_mib"), figure(f, "fill_gateway_rss_after_mib"),
      figure(f, "fill_gateway_peak_mib"), figure(f, "fill_engine_rss_mib"), figure(f, "stats_s"),
      figure(f, "check_s"), figure(f, "filled_compact_s"), figure(f, "filled_defrag_s"));
  std::printf("gateway opening %.2f s beside a raw read of its log %.2f s: %.1fx\n",
              figure(f, "fill_gateway_open_s"), figure(f, "raw_range_s"),
              figure(f, "fill_gateway_open_s") / figure(f, "raw_range_s"));
  const double catch_up = figure(f, "fill_revision") / figure(f, "catch_up_s");
  const double raw = figure(f, "raw_range_keys") / figure(f, "raw_range_s");
  std::printf(
      "robot catch-up from 0: %.1f s, %.0f versions/s (%.0f live); raw range read of the "
      "version keys: %.1f s, %.0f keys/s; ratio %.2f (no target); the robot's process grew "
      "%.0f MiB\n",
      figure(f, "catch_up_s"), catch_up, figure(f, "catch_up_live"), figure(f, "raw_range_s"), raw,
      catch_up / raw, figure(f, "catch_up_robot_mib"));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "store_etcd_gateway_bench: the store through a corrections_store --backend etcd gateway, "
      "beside raw etcd Txns and raw DDS in the same run (issue 23)"};
  Settings s;
  app.add_option("--members", s.members, "members of the etcd cluster it starts")
      ->capture_default_str()
      ->check(CLI::Range(1, 7));
  app.add_option("--single", s.single, "waiting submissions")
      ->capture_default_str()
      ->check(CLI::Range(2, 1000000));
  app.add_option("--rounds", s.rounds, "pipelined rounds")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--in-flight", s.in_flight, "pipelined submissions per round")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--batched", s.batched, "raw Txns of 40 additions (the pipelined floor)")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  app.add_option("--propagation", s.propagation, "submissions timed to the robots")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--robots", s.robots, "robot processes")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  app.add_option("--fill", s.fill,
                 "then store this many corrections (1000000 for issue 23) and measure size, "
                 "opening, stats and a robot's catch-up (0: not)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000000));
  app.add_flag("--skip-speed", s.skip_speed, "only the --fill part");
  app.add_flag("--check", s.check, "with --fill: also time `corrections_store check`");
  app.add_option("--domain", s.domain, "DDS domain (default: one from the pid)")
      ->check(CLI::Range(0, 232));
  app.add_option("--participant-profile", s.profile, "participant profile")->capture_default_str();
  app.add_option("--qos-file", s.qos_file, "Fast DDS XML profiles");
  app.add_flag("--keep", s.keep, "keep the work folder (etcd data, logs) in $TMPDIR");
  CLI11_PARSE(app, argc, argv);
  if (s.skip_speed && s.fill == 0) {
    std::fprintf(stderr, "store_etcd_gateway_bench: --skip-speed needs --fill N\n");
    return 2;
  }
  cdemo::util::StopSignal stop;
  try {
    WorkDir dir(s.keep);
    fs::create_directories(dir.path() / "etcd");
    etcd::LocalCluster cluster((dir.path() / "etcd").string(),
                               etcd::LocalCluster::Options{s.members, 0, CDEMO_ETCD_SERVER});
    if (!cluster.wait_ready()) throw std::runtime_error("etcd did not become ready");
    std::printf("store_etcd_gateway_bench: %d etcd members, data in %s; load average %s\n",
                s.members, dir.path().c_str(), load_average().c_str());
    std::fflush(stdout);
    Bench bench(s, dir.path(), cluster);
    if (!s.skip_speed) {
      bench.speed();
      print_speed(bench.figures, s.robots);
    }
    if (s.fill > 0) {
      bench.fill();
      print_fill(bench.figures, s.fill);
    }
    std::printf("load average at the end: %s\n", load_average().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "store_etcd_gateway_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
