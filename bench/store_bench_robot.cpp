// A robot for store_bench: follows the live correction set and, on SIGTERM, writes
// the delay (ns) from each correction's submission (its state.time_ns, on the
// system-wide monotonic clock) to its arrival in this process's live set. Beside it,
// the raw floor: the delay of each sample on the bench's fan-out topic (same type
// and QoS as the corrections topic, no store), written to <out>.raw.
// With --echo it is instead the far end of the raw request/reply floor: it answers
// every request on the echo topic at once, from the DDS thread.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "cdemo/dds/topics.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/signals.hpp"
#include "store_bench_topics.hpp"

namespace {

bool write_delays(const std::string& path, const std::vector<std::int64_t>& delays) {
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) return false;
  for (auto d : delays) std::fprintf(out, "%lld\n", static_cast<long long>(d));
  return std::fclose(out) == 0;
}

void announce_ready(const std::string& out_path) {
  std::FILE* ready = std::fopen((out_path + ".ready").c_str(), "w");
  if (ready != nullptr) std::fclose(ready);
}

void wait_for_stop() {
  while (!cdemo::util::StopSignal::wait_for(std::chrono::milliseconds(100))) {
  }
}

int echo(cdemo::dds::Participant& participant, const std::string& out_path) {
  cdemo::dds::Writer<cdemo::msg::CorrectionReplyPubSubType> replies(
      participant, cdemo::bench::kEchoReplyTopic, cdemo::dds::kCommandWriterProfile);
  cdemo::dds::Reader<cdemo::msg::CorrectionSubmitPubSubType> requests(
      participant, cdemo::bench::kEchoRequestTopic, cdemo::dds::kCommandReaderProfile,
      [&](const cdemo::msg::CorrectionSubmit& s, const auto& /*info*/) {
        cdemo::msg::CorrectionReply reply;
        reply.client_id(s.client_id());
        reply.request_id(s.request_id());
        reply.incarnation(s.incarnation());
        reply.status(cdemo::msg::REPLY_COMMITTED);
        (void)replies.write(reply);
      });
  announce_ready(out_path);
  wait_for_stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using cdemo::util::in_range;
  using cdemo::util::kMaxDomainId;
  CLI::App app{"store_bench_robot: measures correction propagation for store_bench"};
  cdemo::dds::DdsOptions options;
  std::uint32_t robot_id = 1;
  std::string out_path;
  bool echo_mode = false;
  app.add_option("--domain", options.domain_id, "DDS domain")
      ->required()
      ->check(in_range(0, kMaxDomainId));
  app.add_option("--participant-profile", options.participant_profile, "participant profile")
      ->capture_default_str();
  app.add_option("--qos-file", options.qos_file, "Fast DDS XML profiles");
  app.add_option("--robot-id", robot_id, "robot id")
      ->required()
      ->check(in_range<std::uint32_t>(1, UINT32_MAX));
  app.add_option("--out", out_path, "latency file")->required();
  app.add_flag("--echo", echo_mode, "answer the bench's raw requests instead");
  CLI11_PARSE(app, argc, argv);
  cdemo::util::StopSignal stop;
  cdemo::dds::Participant participant(options, "store_bench_robot");
  if (echo_mode) return echo(participant, out_path);
  const auto started = std::chrono::steady_clock::now().time_since_epoch().count();
  std::mutex mutex;
  std::vector<std::int64_t> delays;
  std::vector<std::int64_t> raw_delays;
  delays.reserve(100000);
  raw_delays.reserve(100000);
  cdemo::dds::Reader<cdemo::msg::CorrectionPubSubType> fan_out(
      participant, cdemo::bench::kFanOutTopic, cdemo::dds::kCorrectionsReaderProfile,
      [&](const cdemo::msg::Correction& c, const auto& /*info*/) {
        const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
        std::lock_guard lock(mutex);
        raw_delays.push_back(now - static_cast<std::int64_t>(c.state().time_ns()));
      });
  cdemo::store_client::LiveCorrectionSet live(participant, 1000 + robot_id, {}, "");
  live.on_change([&](const cdemo::core::Correction& c) {
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    if (c.state.time_ns < started) return;  // history from before this run
    std::lock_guard lock(mutex);
    delays.push_back(now - c.state.time_ns);
  });
  announce_ready(out_path);
  wait_for_stop();
  std::lock_guard lock(mutex);
  return write_delays(out_path, delays) && write_delays(out_path + ".raw", raw_delays) ? 0 : 1;
}
