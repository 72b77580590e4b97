#include "cdemo/agent/status_command.hpp"

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <condition_variable>
#include <cstdio>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <map>
#include <mutex>
#include <string>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"

namespace cdemo::agent {
namespace {

namespace msg = cdemo::msg;

// The newest status of each robot whose writer is alive, filled by the DDS thread.
class StatusCollector {
 public:
  void add(const msg::RobotStatus& status, const eprosima::fastdds::dds::SampleInfo& info) {
    {
      std::lock_guard lock(mutex_);
      if (info.instance_state == eprosima::fastdds::dds::ALIVE_INSTANCE_STATE) {
        latest_[status.robot_id()] = status;
      } else {
        latest_.erase(status.robot_id());
      }
    }
    changed_.notify_all();
  }

  // Waits until `robot_id` (or, without one, any robot) is seen, then `settle` more for
  // the others; at most until `deadline`.
  std::map<std::uint32_t, msg::RobotStatus> wait(std::optional<std::uint32_t> robot_id,
                                                 std::chrono::steady_clock::time_point deadline,
                                                 std::chrono::milliseconds settle) {
    std::unique_lock lock(mutex_);
    const auto found = [&] { return robot_id ? latest_.count(*robot_id) > 0 : !latest_.empty(); };
    if (changed_.wait_until(lock, deadline, found) && !robot_id) {
      const auto until = std::min(deadline, std::chrono::steady_clock::now() + settle);
      changed_.wait_until(lock, until, [] { return false; });
    }
    return latest_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::uint32_t, msg::RobotStatus> latest_;
};

// One line per robot; true when the robot reports its revisions at risk.
bool print_one(const msg::RobotStatus& s, std::uint64_t now_ns) {
  const double age_s = now_ns > s.time_ns() ? static_cast<double>(now_ns - s.time_ns()) / 1e9 : 0.0;
  const bool at_risk = s.pending_corrections() > 0 && !s.store_reachable();
  std::printf(
      "robot %u: %s, %s, trial %u, corrections revision %llu (%u live), %u pending, store "
      "%s, %u deadline misses, last decision %s by %s, updated %.1f s ago%s\n",
      s.robot_id(), s.mode().c_str(), s.fsm_state().c_str(), s.trial(),
      static_cast<unsigned long long>(s.corrections_revision()), s.live_corrections(),
      s.pending_corrections(), s.store_reachable() ? "reachable" : "unreachable",
      s.deadline_misses(), s.last_decision().size() == 0 ? "-" : s.last_decision().c_str(),
      s.last_decider().size() == 0 ? "-" : s.last_decider().c_str(), age_s,
      at_risk ? " (AT RISK: revisions not acknowledged and no store)" : "");
  return at_risk;
}

}  // namespace

int print_robot_status(const dds::DdsOptions& options, std::optional<std::uint32_t> robot_id,
                       std::chrono::milliseconds timeout) {
  StatusCollector collector;
  dds::Participant participant(options, "robot_agent_status");
  dds::Reader<msg::RobotStatusPubSubType> reader(
      participant, dds::kRobotStatusTopic, dds::kStatusReaderProfile,
      [&collector](const msg::RobotStatus& status, const eprosima::fastdds::dds::SampleInfo& info) {
        collector.add(status, info);
      });
  const auto robots = collector.wait(robot_id, std::chrono::steady_clock::now() + timeout,
                                     std::chrono::milliseconds(500));
  const std::string which = robot_id ? "robot " + std::to_string(*robot_id) : "robot";
  if (robot_id ? robots.count(*robot_id) == 0 : robots.empty()) {
    std::printf("unreachable: no %s on DDS domain %d within %lld ms\n", which.c_str(),
                options.domain_id, static_cast<long long>(timeout.count()));
    return 2;
  }
  const std::uint64_t now_ns = dds::wall_clock_ns();
  bool any_at_risk = false;
  for (const auto& [id, status] : robots) {
    if (robot_id && id != *robot_id) continue;
    any_at_risk = print_one(status, now_ns) || any_at_risk;
  }
  return any_at_risk ? 1 : 0;
}

}  // namespace cdemo::agent
