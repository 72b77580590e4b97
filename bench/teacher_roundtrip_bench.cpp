// Teacher round trip, robot -> station -> robot, beside its floor measured in the same
// run between the same two processes: a raw Fast DDS request/reply (a DecisionRequest
// on cdemo/ping, echoed as a TeacherFeedback on cdemo/pong by `teacher_station
// --answer-pings` on the DDS thread, same participant, same profiles). The robot side
// is a TeacherDecisionMaker in this process. Three answer paths, each with a station
// of its own:
//   approve-all          answered on the station's DDS thread (its request handler);
//   approve-after-truth  the oracle's path: WorldTruth then request, queued, matched and
//                        answered by the headless loop (without the oracle's simulations);
//   curses               the interactive station in a pseudo-terminal, 80x24, with this
//                        process as a teacher who presses `a` the moment the request is
//                        drawn: request -> screen -> key -> answer.
// Floor and path alternate in blocks of 50, so that a noisy moment hits both. Prints
// p50/p90/p99/max of each, the floor's, and the ratios (target: path p99 <= 2x floor p99).
//
// --domain, --participant-profile, --qos-file, --interface and --partition are passed to
// the station too; with --external the bench starts no station and measures one already
// running elsewhere (started with --answer-pings and the same DDS options), so that the
// round trip can be measured across hosts.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/teacher_link/teacher_decision_maker.hpp"
#include "cdemo/util/statistics.hpp"

extern char** environ;

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace dds = cdemo::dds;
namespace msg = cdemo::msg;

constexpr std::uint32_t kRobot = 1;

struct Options {
  dds::DdsOptions dds;
  std::vector<std::string> paths{"approve-all", "approve-after-truth", "curses"};
  int requests = 1000;
  bool external = false;
};

// The station's command line: its mode and the bench's DDS options.
std::vector<std::string> station_args(const Options& o, const std::string& path) {
  std::vector<std::string> args{
      CDEMO_TEACHER_STATION,           "--answer-pings",        "--domain",
      std::to_string(o.dds.domain_id), "--participant-profile", o.dds.participant_profile};
  if (path == "curses") {
    // Nothing pending between requests: no redraw timer, only the request wakes it.
    args.insert(args.end(), {"--teacher-id", "bench", "--idle-redraw-ms", "60000"});
  } else {
    args.insert(args.end(), {"--auto", path, "--log-level", "warn"});
  }
  if (!o.dds.qos_file.empty()) args.insert(args.end(), {"--qos-file", o.dds.qos_file});
  if (!o.dds.interface.empty()) args.insert(args.end(), {"--interface", o.dds.interface});
  if (!o.dds.partition.empty()) args.insert(args.end(), {"--partition", o.dds.partition});
  // With $CDEMO_BENCH_PKI (make-certs.sh with robot-1 and teacher-bench), both ends run
  // DDS Security: the cost of security (docs/security.md).
  if (const char* pki = std::getenv("CDEMO_BENCH_PKI"); pki != nullptr) {
    args.insert(args.end(), {"--security-dir", std::string(pki) + "/teacher-bench"});
  }
  return args;
}

// The station as a child process, headless or on a pseudo-terminal; stopped with
// SIGTERM (then SIGKILL) and reaped on destruction.
class Station {
 public:
  Station(const Options& o, const std::string& path) {
    const auto args = station_args(o, path);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // Everything exec needs is made before fork: the child only calls exec and _exit.
    std::vector<std::string> env_text{"TERM=xterm-256color"};
    for (char** e = environ; *e != nullptr; ++e) {
      if (std::string(*e).rfind("TERM=", 0) != 0) env_text.emplace_back(*e);
    }
    std::vector<char*> envp;
    for (const auto& e : env_text) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    if (path == "curses") {
      winsize size{};
      size.ws_row = 24;
      size.ws_col = 80;
      pid_ = forkpty(&pty_, nullptr, nullptr, &size);
    } else {
      pid_ = fork();
    }
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      execve(argv[0], argv.data(), envp.data());
      _exit(127);
    }
  }
  ~Station() {
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 300; ++i) {
      if (pty_ >= 0) drain(0ms);  // a full terminal would block its exit
      if (waitpid(pid_, &status, WNOHANG) == pid_) break;
      std::this_thread::sleep_for(10ms);
      if (i == 299) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
      }
    }
    if (pty_ >= 0) close(pty_);
  }
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

  // Reads what the screen wrote until it has been quiet for `quiet`; the bytes read.
  std::size_t drain(std::chrono::milliseconds quiet) {
    std::size_t total = 0;
    std::array<char, 65536> buffer{};
    pollfd p{pty_, POLLIN, 0};
    while (poll(&p, 1, static_cast<int>(quiet.count())) > 0) {
      const ssize_t n = read(pty_, buffer.data(), buffer.size());
      if (n <= 0) break;
      total += static_cast<std::size_t>(n);
    }
    return total;
  }
  // Waits up to `timeout` for the screen to write anything; true if it did.
  bool wait_output(std::chrono::milliseconds timeout) {
    pollfd p{pty_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    std::array<char, 65536> buffer{};
    return read(pty_, buffer.data(), buffer.size()) > 0;
  }
  void press(char key) { (void)!write(pty_, &key, 1); }

 private:
  pid_t pid_ = -1;
  int pty_ = -1;
};

// The floor of the terminal's part of the curses path: a byte written to a pty, read by
// a process on its other side (raw, no echo, as the station's terminal is set) and
// written back, read here. The station's path has this hop twice over (the screen to
// the teacher, the key to the station), so one echo is the pair of them.
class PtyEcho {
 public:
  PtyEcho() {
    const std::array<const char*, 4> argv{"/bin/sh", "-c", "stty raw -echo && exec cat", nullptr};
    winsize size{};
    size.ws_row = 24;
    size.ws_col = 80;
    pid_ = forkpty(&pty_, nullptr, nullptr, &size);
    if (pid_ < 0) throw std::runtime_error("forkpty failed");
    if (pid_ == 0) {
      execv(argv[0], const_cast<char* const*>(argv.data()));
      _exit(127);
    }
    // Ready once an echo comes back (stty has run); the bytes before it are discarded.
    for (int i = 0; i < 200 && !echo(50ms); ++i) {
    }
  }
  ~PtyEcho() {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    close(pty_);
  }
  PtyEcho(const PtyEcho&) = delete;
  PtyEcho& operator=(const PtyEcho&) = delete;

  // Microseconds for one byte there and back, or nullopt if none came in `timeout`.
  std::optional<double> time_echo() {
    const auto start = Clock::now();
    if (!echo(100ms)) return std::nullopt;
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
  }

 private:
  bool echo(std::chrono::milliseconds timeout) {
    const char key = 'a';
    if (write(pty_, &key, 1) != 1) return false;
    pollfd p{pty_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    std::array<char, 256> buffer{};
    return read(pty_, buffer.data(), buffer.size()) > 0;
  }

  pid_t pid_ = -1;
  int pty_ = -1;
};

msg::DecisionRequest ping_request(std::uint64_t id, const cdemo::core::DecisionConfig& config) {
  msg::DecisionRequest r;
  r.robot_id(kRobot);
  r.request_id(id);
  r.point(msg::DECISION_ACTION);
  r.state(dds::to_msg(cdemo::core::make_open_state(config, 0.2F, 2.0F)));
  r.proposal(dds::to_msg(cdemo::core::Choice{cdemo::core::Action::kShoot, -1}));
  r.match_choice(dds::to_msg(cdemo::core::Choice{}));
  r.deadline_ns(dds::wall_clock_ns() + 2'000'000'000ULL);
  r.mode("demo");
  return r;
}

// The floor's robot end: a raw writer and a raw reader, the reply waited for on a
// condition variable as TeacherDecisionMaker waits for an answer.
class Pinger {
 public:
  explicit Pinger(dds::Participant& participant)
      : writer_(participant, dds::kPingTopic, dds::kCommandWriterProfile),
        reader_(
            participant, dds::kPongTopic, dds::kCommandReaderProfile,
            [this](const msg::TeacherFeedback& pong, const auto&) {
              {
                std::lock_guard lock(mutex_);
                last_ = pong.request_id();
              }
              changed_.notify_all();
            },
            {}, kRobot) {}
  [[nodiscard]] bool matched() const { return writer_.matched() > 0 && reader_.matched() > 0; }
  // Microseconds from the write to the echo, nullopt when none came in 2 s.
  std::optional<double> ping(const msg::DecisionRequest& request) {
    const auto start = Clock::now();
    if (!writer_.write(request)) return std::nullopt;
    std::unique_lock lock(mutex_);
    if (!changed_.wait_for(lock, 2s, [&] { return last_ == request.request_id(); })) {
      return std::nullopt;
    }
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
  }

 private:
  dds::Writer<msg::DecisionRequestPubSubType> writer_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t last_ = 0;
  dds::Reader<msg::TeacherFeedbackPubSubType> reader_;
};

struct Figures {
  std::vector<double> path_us;
  std::vector<double> floor_us;
  std::vector<double> pty_us;  // curses: the terminal's floor (PtyEcho)
  int misses = 0;              // requests not answered by the teacher before the deadline
  int lost_pings = 0;          // pings with no echo in 2 s
  int key_repeats = 0;         // curses: `a` pressed again because the first press found no request
};

// The robot's end of one path: the decision maker, the pinger, and a truth writer.
struct Robot {
  explicit Robot(const Options& o)
      : participant(o.dds, "bench_robot"),
        maker(participant, kRobot, cdemo::teacher_link::TeacherMode::kDemo, decision_config,
              link_config(), nullptr, [](const cdemo::core::Correction&) {}),
        pinger(participant),
        truths(participant, dds::kWorldTruthTopic, dds::kCommandWriterProfile) {}
  static cdemo::teacher_link::TeacherLinkConfig link_config() {
    cdemo::teacher_link::TeacherLinkConfig c;
    c.deadline = 2000ms;
    return c;
  }
  bool ready() const {
    return maker.teachers_matched() > 0 && pinger.matched() && truths.matched() > 0;
  }

  cdemo::core::DecisionConfig decision_config;
  dds::Participant participant;
  cdemo::teacher_link::TeacherDecisionMaker maker;
  Pinger pinger;
  dds::Writer<msg::WorldTruthPubSubType> truths;
};

// One request through the station's answer path; microseconds, or nullopt for a miss.
std::optional<double> ask(Robot& robot, Station* screen, const std::string& path,
                          cdemo::behavior::DecisionContext& context, Figures& figures) {
  auto timed = [&robot, &path, context] {
    const auto start = Clock::now();
    if (path == "approve-after-truth") {
      msg::WorldTruth truth;  // the robot's simulator publishes it just before the request
      truth.robot_id(kRobot);
      truth.request_id(context.request_id);
      truth.scenario("case1");
      truth.time_limit_s(180.0F);
      (void)robot.truths.write(truth);
    }
    const auto decision = robot.maker.decide(context);
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - start).count();
    return std::pair{decision.source == cdemo::core::DecisionSource::kTeacher, us};
  };
  std::pair<bool, double> result;
  if (screen == nullptr) {
    result = timed();
  } else {
    screen->drain(5ms);  // the redraw after the last answer
    auto pending = std::async(std::launch::async, timed);
    // The teacher reads the screen and answers the moment the request is drawn.
    const auto give_up = Clock::now() + 2500ms;
    bool drawn = false;
    while (pending.wait_for(0ms) != std::future_status::ready && Clock::now() < give_up) {
      if (!drawn) {
        drawn = screen->wait_output(100ms);
        if (drawn) screen->press('a');
      } else if (pending.wait_for(50ms) != std::future_status::ready) {
        screen->press('a');  // drawn, but not this request yet: press again
        ++figures.key_repeats;
      }
    }
    result = pending.get();
  }
  if (!result.first) return std::nullopt;
  return result.second;
}

Figures measure(const Options& o, const std::string& path) {
  std::optional<Station> station;
  if (!o.external) station.emplace(o, path);
  Robot robot(o);
  const auto matched_by = Clock::now() + 20s;
  while (!robot.ready() && Clock::now() < matched_by) std::this_thread::sleep_for(10ms);
  if (!robot.ready()) throw std::runtime_error(path + ": the station did not match");
  std::this_thread::sleep_for(500ms);  // the station's writers match a little after
  if (station && path == "curses") station->drain(200ms);
  Station* screen = path == "curses" && station ? &*station : nullptr;
  std::optional<PtyEcho> terminal;
  if (screen != nullptr) terminal.emplace();

  cdemo::behavior::DecisionContext context;
  context.robot_id = kRobot;
  context.state = cdemo::core::make_open_state(robot.decision_config, 0.2F, 2.0F);
  std::uint64_t counter = static_cast<std::uint64_t>(getpid()) << 32;
  Figures figures;
  constexpr int kBlock = 50;
  const int warmup = kBlock;
  for (int done = -warmup; done < o.requests; done += kBlock) {
    const bool keep = done >= 0;
    for (int i = 0; i < kBlock; ++i) {
      const auto us = robot.pinger.ping(ping_request(++counter, robot.decision_config));
      if (!us) ++figures.lost_pings;
      if (us && keep) figures.floor_us.push_back(*us);
      if (!terminal) continue;
      const auto echoed = terminal->time_echo();
      if (echoed && keep) figures.pty_us.push_back(*echoed);
    }
    for (int i = 0; i < kBlock; ++i) {
      context.request_id = ++counter;
      context.point = i % 2 == 0 ? cdemo::core::DecisionPoint::kAction
                                 : cdemo::core::DecisionPoint::kDribbleDirection;
      const auto us = ask(robot, screen, path, context, figures);
      if (!us) ++figures.misses;
      if (us && keep) figures.path_us.push_back(*us);
    }
  }
  return figures;
}

using cdemo::util::percentile;

std::string load_average() {
  std::array<double, 3> load{};
  if (getloadavg(load.data(), 3) != 3) return "unknown";
  std::ostringstream out;
  out << load[0] << " " << load[1] << " " << load[2];
  return out.str();
}

void report(const std::string& path, const Figures& f) {
  const double p50 = percentile(f.path_us, 0.5);
  const double p99 = percentile(f.path_us, 0.99);
  const double floor50 = percentile(f.floor_us, 0.5);
  const double floor99 = percentile(f.floor_us, 0.99);
  std::printf(
      "%-20s round trip us: p50 %7.1f p90 %7.1f p99 %7.1f max %8.1f (%zu, %d misses%s)\n"
      "%-20s floor (raw DDS ping, same processes) us: p50 %7.1f p90 %7.1f p99 %7.1f max %8.1f "
      "(%zu, %d lost)\n"
      "%-20s ratio p50 %.2fx, p99 %.2fx (target p99 <= 2.00x): %s\n",
      path.c_str(), p50, percentile(f.path_us, 0.9), p99, percentile(f.path_us, 1.0),
      f.path_us.size(), f.misses,
      f.key_repeats > 0 ? (", " + std::to_string(f.key_repeats) + " key repeats").c_str() : "", "",
      floor50, percentile(f.floor_us, 0.9), floor99, percentile(f.floor_us, 1.0), f.floor_us.size(),
      f.lost_pings, "", floor50 > 0 ? p50 / floor50 : 0.0, floor99 > 0 ? p99 / floor99 : 0.0,
      floor99 > 0 && p99 <= 2.0 * floor99 ? "met" : "NOT met");
  if (!f.pty_us.empty()) {
    // The path's own floor: the DDS round trip plus the terminal's, which no station
    // drawn on a terminal can avoid (percentiles added: an upper bound of the sum's).
    const double pty50 = percentile(f.pty_us, 0.5);
    const double pty99 = percentile(f.pty_us, 0.99);
    std::printf(
        "%-20s floor (pty echo, raw mode, same host) us: p50 %7.1f p90 %7.1f p99 %7.1f max "
        "%8.1f (%zu)\n"
        "%-20s ratio to DDS + pty floors: p50 %.2fx, p99 %.2fx\n",
        "", pty50, percentile(f.pty_us, 0.9), pty99, percentile(f.pty_us, 1.0), f.pty_us.size(), "",
        p50 / (floor50 + pty50), p99 / (floor99 + pty99));
  }
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Teacher round trip per answer path, beside a raw DDS round trip (docs/teacher_station.md)."};
  Options o;
  o.dds.domain_id = 225 + static_cast<int>(getpid() % 7);
  std::string paths = "approve-all,approve-after-truth,curses";
  app.add_option("--domain", o.dds.domain_id, "DDS domain id (default: 225 + pid % 7)");
  app.add_option("--participant-profile", o.dds.participant_profile,
                 "participant profile (cdemo_loopback, cdemo_lan, ...)")
      ->capture_default_str();
  app.add_option("--qos-file", o.dds.qos_file, "Fast DDS XML profiles file");
  app.add_option("--interface", o.dds.interface, "network interface for DDS");
  app.add_option("--partition", o.dds.partition, "DDS partition");
  app.add_option("--paths", paths, "comma-separated: approve-all, approve-after-truth, curses")
      ->capture_default_str();
  app.add_option("--requests", o.requests, "measured requests (and pings) per path")
      ->check(CLI::Range(50, 1000000))
      ->capture_default_str();
  app.add_flag("--external", o.external,
               "start no station: measure one already running with --answer-pings (another "
               "host); --paths names what it answers with");
  CLI11_PARSE(app, argc, argv);
  o.paths.clear();
  std::stringstream list(paths);
  for (std::string p; std::getline(list, p, ',');) o.paths.push_back(p);
  if (const char* pki = std::getenv("CDEMO_BENCH_PKI"); pki != nullptr) {
    o.dds.security_dir = std::string(pki) + "/robot-1";
  }
  spdlog::set_level(spdlog::level::warn);  // a log line per answer would be measured too
  std::printf("teacher round trip: domain %d, profile %s, %d requests per path; load %s\n",
              o.dds.domain_id, o.dds.participant_profile.c_str(), o.requests,
              load_average().c_str());
  int failures = 0;
  for (const auto& path : o.paths) {
    if (o.external && path == "curses") {
      std::printf("%s: not with --external (the bench drives the terminal)\n", path.c_str());
      continue;
    }
    try {
      report(path, measure(o, path));
    } catch (const std::exception& e) {
      std::printf("%s: %s\n", path.c_str(), e.what());
      ++failures;
    }
  }
  std::printf("load at the end %s\n", load_average().c_str());
  return failures == 0 ? 0 : 1;
}
