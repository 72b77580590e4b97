// Round trip from a decision request to the robot receiving the scripted teacher's
// answer: TeacherDecisionMaker here, `teacher_station --auto approve-all` as its own
// process, UDP on loopback. Reports p50/p99 over 1,000 requests.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/teacher_link/teacher_decision_maker.hpp"

namespace {

using namespace std::chrono_literals;

class Station {
 public:
  explicit Station(int domain) {
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const std::string domain_text = std::to_string(domain);
      // With $CDEMO_BENCH_PKI (make-certs.sh with robot-1 and teacher-bench), both
      // ends run DDS Security: the cost of security (docs/security.md).
      const char* pki = std::getenv("CDEMO_BENCH_PKI");
      const std::string sec = pki == nullptr ? "" : std::string(pki) + "/teacher-bench";
      if (pki != nullptr) {
        execl(CDEMO_TEACHER_STATION, CDEMO_TEACHER_STATION, "--auto", "approve-all", "--domain",
              domain_text.c_str(), "--log-level", "warn", "--security-dir", sec.c_str(),
              static_cast<char*>(nullptr));
      }
      execl(CDEMO_TEACHER_STATION, CDEMO_TEACHER_STATION, "--auto", "approve-all", "--domain",
            domain_text.c_str(), "--log-level", "warn", static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~Station() {
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 300; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(10ms);
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
  }
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

 private:
  pid_t pid_ = -1;
};

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1) + 0.5);
  return values[std::min(index, values.size() - 1)];
}

void BM_TeacherRoundTrip(benchmark::State& state) {
  spdlog::set_level(spdlog::level::warn);  // a log line per answer would be measured too
  const int domain = 225 + static_cast<int>(getpid() % 7);
  cdemo::dds::DdsOptions options;
  options.domain_id = domain;
  if (const char* pki = std::getenv("CDEMO_BENCH_PKI"); pki != nullptr) {
    options.security_dir = std::string(pki) + "/robot-1";
  }
  Station station(domain);
  cdemo::dds::Participant participant(options, "bench_robot");
  cdemo::teacher_link::TeacherLinkConfig config;
  config.deadline = 2000ms;
  cdemo::core::DecisionConfig decision_config;
  cdemo::teacher_link::TeacherDecisionMaker maker(
      participant, 1, cdemo::teacher_link::TeacherMode::kDemo, decision_config, config, nullptr,
      [](const cdemo::core::Correction&) {});
  const auto matched_by = std::chrono::steady_clock::now() + 20s;
  while (maker.teachers_matched() == 0 && std::chrono::steady_clock::now() < matched_by) {
    std::this_thread::sleep_for(10ms);
  }
  if (maker.teachers_matched() == 0) {
    state.SkipWithError("teacher_station did not match");
    return;
  }
  // The station's feedback writer matches a little after its request reader.
  std::this_thread::sleep_for(500ms);
  cdemo::behavior::DecisionContext context;
  context.robot_id = 1;
  context.state = cdemo::core::make_open_state(decision_config, 0.2F, 2.0F);
  std::uint64_t counter = static_cast<std::uint64_t>(getpid()) << 32;
  constexpr int kWarmup = 50;
  constexpr int kRequests = 1000;
  for (int i = 0; i < kWarmup; ++i) {
    context.request_id = ++counter;
    benchmark::DoNotOptimize(maker.decide(context));
  }
  std::vector<double> micros;
  int misses = 0;
  for (auto _ : state) {
    micros.clear();
    for (int i = 0; i < kRequests; ++i) {
      context.request_id = ++counter;
      context.point = i % 2 == 0 ? cdemo::core::DecisionPoint::kAction
                                 : cdemo::core::DecisionPoint::kDribbleDirection;
      const auto start = std::chrono::steady_clock::now();
      auto decision = maker.decide(context);
      const auto end = std::chrono::steady_clock::now();
      if (decision.source != cdemo::core::DecisionSource::kTeacher) ++misses;
      micros.push_back(std::chrono::duration<double, std::micro>(end - start).count());
    }
  }
  state.counters["p50_us"] = percentile(micros, 0.50);
  state.counters["p90_us"] = percentile(micros, 0.90);
  state.counters["p99_us"] = percentile(micros, 0.99);
  state.counters["max_us"] = percentile(micros, 1.0);
  state.counters["requests"] = static_cast<double>(micros.size());
  state.counters["deadline_misses"] = misses;
}
BENCHMARK(BM_TeacherRoundTrip)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
