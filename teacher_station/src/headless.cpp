#include "headless.hpp"

#include <spdlog/spdlog.h>

#include <map>
#include <mutex>
#include <type_traits>
#include <utility>

#include "cdemo/dds/convert.hpp"
#include "cdemo/util/signals.hpp"

namespace cdemo::station_app {
namespace {

using Key = std::pair<std::uint32_t, std::uint64_t>;

struct Counters {
  std::uint64_t answers = 0;
  std::uint64_t revisions = 0;
  std::uint64_t unanswered = 0;
  std::uint64_t without_truth = 0;
};

}  // namespace

int run_headless(station_link::StationLink& link, station::Policy& policy,
                 const HeadlessOptions& options) {
  Counters counters;
  std::map<Key, station::TruthView> truths;
  struct Waiting {
    station::RequestView request;
    std::chrono::steady_clock::time_point give_up;
  };
  std::map<Key, Waiting> waiting;
  auto last_summary = std::chrono::steady_clock::now();

  std::mutex answer_mutex;  // the DDS thread answers too, when the policy needs no truth
  auto answer = [&](const station::RequestView& request, const station::TruthView* truth) {
    std::lock_guard lock(answer_mutex);
    if (options.silent_after > 0 && counters.answers >= options.silent_after) {
      ++counters.unanswered;
      if (counters.unanswered == 1) {
        spdlog::warn("went silent after {} answers (--silent-after)", counters.answers);
      }
      return;
    }
    auto reply = policy.answer(request, truth);
    if (!reply) {
      ++counters.unanswered;
      spdlog::debug("{} left R{} #{} unanswered", policy.name(), request.robot_id,
                    request.request_id);
      return;
    }
    if (auto sent = link.send(*reply); !sent) {
      spdlog::error("{}", sent.error().message);
      return;
    }
    ++counters.answers;
    if (reply->revise) ++counters.revisions;
    const std::string why = policy.explain_last();
    spdlog::info("R{} #{} {}: {} ({}{}{})", request.robot_id, request.request_id,
                 core::to_string(request.point), station::describe(*reply, request.point),
                 policy.name(), why.empty() ? "" : ": ", why);
  };

  if (!policy.wants_truth()) {
    link.set_request_handler([&](const station::RequestView& request) {
      answer(request, nullptr);
      return true;
    });
  }
  auto answered = [&] {
    std::lock_guard lock(answer_mutex);
    return counters.answers;
  };
  while (!util::StopSignal::requested()) {
    if (options.max_answers > 0 && answered() >= options.max_answers) break;
    link.wait(std::chrono::milliseconds(20));
    for (auto& event : link.drain()) {
      if (auto* request = std::get_if<station::RequestView>(&event)) {
        const Key key{request->robot_id, request->request_id};
        if (!policy.wants_truth()) {
          answer(*request, nullptr);
        } else if (auto it = truths.find(key); it != truths.end()) {
          answer(*request, &it->second);
          truths.erase(it);
        } else {
          waiting[key] = Waiting{*request, std::chrono::steady_clock::now() + options.truth_wait};
        }
      } else if (auto* truth = std::get_if<station::TruthView>(&event)) {
        const Key key{truth->robot_id, truth->request_id};
        if (auto it = waiting.find(key); it != waiting.end()) {
          answer(it->second.request, truth);
          waiting.erase(it);
        } else if (policy.wants_truth()) {
          truths[key] = *truth;
          // The truth normally comes just before its request; old ones are orphans.
          while (truths.size() > 256) truths.erase(truths.begin());
        }
      } else if (auto* notice = std::get_if<station_link::Notice>(&event)) {
        if (notice->warning) spdlog::warn("{}", notice->text);
      } else if (auto* alive = std::get_if<station_link::RobotAlive>(&event)) {
        spdlog::log(alive->alive ? spdlog::level::info : spdlog::level::warn, "robot {} {}",
                    alive->robot_id, alive->alive ? "is alive" : "lost (liveliness lapsed)");
      } else if (auto* robot = std::get_if<station::RobotView>(&event)) {
        spdlog::debug("status R{}: {} {} last {} by {}", robot->robot_id, robot->mode,
                      robot->fsm_state, robot->last_decision, robot->last_decider);
      }
    }
    const auto now = std::chrono::steady_clock::now();
    for (auto it = waiting.begin(); it != waiting.end();) {
      const bool late = dds::wall_clock_ns() + 50'000'000ULL >= it->second.request.deadline_ns;
      if (now >= it->second.give_up || late) {
        ++counters.without_truth;
        spdlog::warn("no world truth for R{} #{}; {} answers without it",
                     it->second.request.robot_id, it->second.request.request_id, policy.name());
        answer(it->second.request, nullptr);
        it = waiting.erase(it);
      } else {
        ++it;
      }
    }
    if (now - last_summary >= options.summary_interval) {
      last_summary = now;
      std::lock_guard lock(answer_mutex);
      spdlog::info("{}: {} answers ({} revisions), {} left unanswered, {} without truth",
                   policy.name(), counters.answers, counters.revisions, counters.unanswered,
                   counters.without_truth);
    }
  }
  link.set_request_handler({});
  std::lock_guard lock(answer_mutex);
  spdlog::info("{} done: {} answers ({} revisions)", policy.name(), counters.answers,
               counters.revisions);
  return 0;
}

}  // namespace cdemo::station_app
