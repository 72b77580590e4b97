// A robot for store_bench: follows the live correction set and, on SIGTERM, writes
// the delay (ns) from each correction's submission (its state.time_ns, on the
// system-wide monotonic clock) to its arrival in this process's live set.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <vector>

#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/signals.hpp"

int main(int argc, char** argv) {
  using cdemo::util::in_range;
  using cdemo::util::kMaxDomainId;
  CLI::App app{"store_bench_robot: measures correction propagation for store_bench"};
  int domain = 0;
  std::uint32_t robot_id = 1;
  std::string out_path;
  app.add_option("--domain", domain, "DDS domain")->required()->check(in_range(0, kMaxDomainId));
  app.add_option("--robot-id", robot_id, "robot id")
      ->required()
      ->check(in_range<std::uint32_t>(1, UINT32_MAX));
  app.add_option("--out", out_path, "latency file")->required();
  CLI11_PARSE(app, argc, argv);
  cdemo::util::StopSignal stop;
  cdemo::dds::DdsOptions options;
  options.domain_id = domain;
  cdemo::dds::Participant participant(options, "store_bench_robot");
  const auto started = std::chrono::steady_clock::now().time_since_epoch().count();
  std::mutex mutex;
  std::vector<std::int64_t> delays;
  delays.reserve(100000);
  cdemo::store_client::LiveCorrectionSet live(participant, 1000 + robot_id, {}, "");
  live.on_change([&](const cdemo::core::Correction& c) {
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    if (c.state.time_ns < started) return;  // history from before this run
    std::lock_guard lock(mutex);
    delays.push_back(now - c.state.time_ns);
  });
  std::FILE* ready = std::fopen((out_path + ".ready").c_str(), "w");
  if (ready != nullptr) std::fclose(ready);
  while (!cdemo::util::StopSignal::wait_for(std::chrono::milliseconds(100))) {
  }
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  if (out == nullptr) return 1;
  std::lock_guard lock(mutex);
  for (auto d : delays) std::fprintf(out, "%lld\n", static_cast<long long>(d));
  std::fclose(out);
  return 0;
}
