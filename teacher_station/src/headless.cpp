#include "headless.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <tuple>
#include <type_traits>
#include <utility>

#include "cdemo/dds/convert.hpp"
#include "cdemo/station/truth_buffer.hpp"
#include "cdemo/util/signals.hpp"
#include "cdemo/util/wait.hpp"

namespace cdemo::station_app {
namespace {

using Key = std::pair<std::uint32_t, std::uint64_t>;

struct Counters {
  std::uint64_t answers = 0;
  std::uint64_t revisions = 0;
  std::uint64_t unanswered = 0;
  std::uint64_t without_truth = 0;
};

// Matches each request with its world truth (when the policy wants it), answers it
// with the policy, and keeps the counts.
class HeadlessTeacher {
 public:
  HeadlessTeacher(station_link::StationLink& link, station::Policy& policy,
                  const HeadlessOptions& options)
      : link_(link),
        policy_(policy),
        options_(options),
        canonical_(options.canonical_robots.begin(), options.canonical_robots.end()) {}

  // The DDS thread answers too, when the policy needs no truth.
  void answer(const station::RequestView& request, const station::TruthView* truth) {
    std::lock_guard lock(mutex_);
    // Robots publish a pending request again until it is answered: answer each once.
    if (!first_time(Key{request.robot_id, request.request_id})) {
      resend_if_lost(Key{request.robot_id, request.request_id});
      return;
    }
    if (options_.silent_after > 0 && counters_.answers >= options_.silent_after) {
      ++counters_.unanswered;
      if (counters_.unanswered == 1) {
        spdlog::warn("went silent after {} answers (--silent-after)", counters_.answers);
      }
      return;
    }
    auto reply = policy_.answer(request, truth);
    if (!reply) {
      ++counters_.unanswered;
      spdlog::debug("{} left R{} #{} unanswered", policy_.name(), request.robot_id,
                    request.request_id);
      return;
    }
    if (auto sent = link_.send(*reply, policy_.explain_last()); !sent) {
      spdlog::error("{}", sent.error().message);
      return;
    }
    sent_[Key{request.robot_id, request.request_id}] = {*reply, std::chrono::steady_clock::now()};
    ++counters_.answers;
    // An answer given on the DDS thread wakes the loop, which stops at max_answers.
    if (options_.max_answers > 0 && counters_.answers >= options_.max_answers) done_.notify();
    if (reply->revise) ++counters_.revisions;
    const std::string why = policy_.explain_last();
    spdlog::info("R{} #{} {}: {} ({}{}{})", request.robot_id, request.request_id,
                 core::to_string(request.point), station::describe(*reply, request.point),
                 policy_.name(), why.empty() ? "" : ": ", why);
  }

  [[nodiscard]] std::uint64_t answers() {
    std::lock_guard lock(mutex_);
    return counters_.answers;
  }

  // The loop's thread: one return from its wait (`timed_out`: with nothing readable).
  void note_wakeup(bool timed_out) {
    ++wakeups_;
    if (timed_out) ++timer_wakeups_;
    if (options_.stats != nullptr) {
      ++options_.stats->wakeups;
      if (timed_out) ++options_.stats->timer_wakeups;
    }
  }

  // Readable once max_answers answers were given.
  [[nodiscard]] int done_fd() const { return done_.fd(); }

  // When expire_waiting() next has something to do: the earliest request that waits for
  // its truth gives up (its own wait, or 50 ms before its deadline); nullopt: none waits.
  [[nodiscard]] std::optional<std::chrono::steady_clock::time_point> next_expiry() const {
    std::optional<std::chrono::steady_clock::time_point> earliest;
    const auto now = std::chrono::steady_clock::now();
    const std::uint64_t wall_now = dds::wall_clock_ns();
    for (const auto& [key, waiting] : waiting_) {
      const std::uint64_t late_ns = waiting.request.deadline_ns > 50'000'000ULL
                                        ? waiting.request.deadline_ns - 50'000'000ULL
                                        : 0;
      const auto late = now + std::chrono::nanoseconds(late_ns > wall_now ? late_ns - wall_now : 0);
      const auto due = std::min(waiting.give_up, late);
      if (!earliest || due < *earliest) earliest = due;
    }
    for (const auto& due : canonical_timeouts()) {
      if (!earliest || due < *earliest) earliest = due;
    }
    return earliest;
  }

  void on_event(station_link::Event& event) {
    if (auto* request = std::get_if<station::RequestView>(&event)) {
      on_request(*request);
    } else if (auto* truth = std::get_if<station::TruthView>(&event)) {
      on_truth(*truth);
    } else if (auto* notice = std::get_if<station_link::Notice>(&event)) {
      if (notice->warning) spdlog::warn("{}", notice->text);
    } else if (auto* alive = std::get_if<station_link::RobotAlive>(&event)) {
      spdlog::log(alive->alive ? spdlog::level::info : spdlog::level::warn, "robot {} {}",
                  alive->robot_id, alive->alive ? "is alive" : "lost (liveliness lapsed)");
      if (alive->alive) {
        lost_since_.erase(alive->robot_id);
      } else {
        lost_since_.emplace(alive->robot_id, std::chrono::steady_clock::now());
      }
    } else if (auto* robot = std::get_if<station::RobotView>(&event)) {
      if (robot->fsm_state == "trials_done") finished_.insert(robot->robot_id);
      spdlog::debug("status R{}: {} {} last {} by {}", robot->robot_id, robot->mode,
                    robot->fsm_state, robot->last_decision, robot->last_decider);
    }
  }

  // Requests whose truth did not come in time are answered without it.
  void expire_waiting() {
    const auto now = std::chrono::steady_clock::now();
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      const bool late = dds::wall_clock_ns() + 50'000'000ULL >= it->second.request.deadline_ns;
      if (now >= it->second.give_up || late) {
        {
          std::lock_guard lock(mutex_);
          ++counters_.without_truth;
        }
        spdlog::warn("no world truth for R{} #{}; {} answers without it",
                     it->second.request.robot_id, it->second.request.request_id, policy_.name());
        answer(it->second.request, nullptr);
        it = waiting_.erase(it);
      } else {
        ++it;
      }
    }
  }

  // The canonical order: while every listed robot waits for an answer (or has
  // finished), answer the request with the smallest (session time, robot id), then
  // let that robot run to its next request. Each robot's requests come in increasing
  // session time, so this answers all requests in that order whatever the timing.
  void advance_canonical() {
    const auto now = std::chrono::steady_clock::now();
    while (!blocked_.empty()) {
      for (const std::uint32_t robot : canonical_) {
        if (blocked_.count(robot) == 0 && !finished(robot, now)) return;  // still running
      }
      auto next =
          std::min_element(blocked_.begin(), blocked_.end(), [](const auto& a, const auto& b) {
            const auto& x = a.second.request;
            const auto& y = b.second.request;
            return std::tie(x.session_time_s, x.robot_id) < std::tie(y.session_time_s, y.robot_id);
          });
      const station::RequestView request = next->second.request;
      std::optional<station::TruthView> truth;
      if (policy_.wants_truth()) {
        truth = truths_.take(request.robot_id, request.request_id);
        if (!truth && now < next->second.since + options_.canonical_truth_wait) return;
        if (!truth) {
          std::lock_guard lock(mutex_);
          ++counters_.without_truth;
          spdlog::error(
              "no world truth for R{} #{} after {} ms; {} answers without it (this run's "
              "answers may now differ from a rerun's)",
              request.robot_id, request.request_id, options_.canonical_truth_wait.count(),
              policy_.name());
        }
      }
      blocked_.erase(next);
      answer(request, truth ? &*truth : nullptr);
    }
  }

  void summary(const char* what) {
    std::lock_guard lock(mutex_);
    spdlog::info(
        "{}{}: {} answers ({} revisions), {} left unanswered, {} without truth; {} loop "
        "wake-ups ({} timeouts)",
        policy_.name(), what, counters_.answers, counters_.revisions, counters_.unanswered,
        counters_.without_truth, wakeups_, timer_wakeups_);
  }

 private:
  struct Waiting {
    station::RequestView request;
    std::chrono::steady_clock::time_point give_up;
  };

  // Lock held. False for a request seen before (the newest 4,096 are remembered).
  bool first_time(const Key& key) {
    if (!handled_.insert(key).second) return false;
    handled_order_.push_back(key);
    if (handled_order_.size() > 4096) {
      handled_.erase(handled_order_.front());
      sent_.erase(handled_order_.front());
      handled_order_.pop_front();
    }
    return true;
  }

  // Lock held. A robot that still asks 1.5 s after our answer (it republishes every
  // second) did not get it: the answer was lost while the endpoints matched.
  void resend_if_lost(const Key& key) {
    auto it = sent_.find(key);
    const auto now = std::chrono::steady_clock::now();
    if (it == sent_.end() || now - it->second.second < std::chrono::milliseconds(1500)) return;
    it->second.second = now;
    spdlog::warn("R{} #{} still asks; answer sent again", key.first, key.second & 0xFFFFFFFFULL);
    if (auto sent = link_.send(it->second.first); !sent) spdlog::error("{}", sent.error().message);
  }

  // A robot that lost its liveliness counts as finished only after a while: a loaded
  // machine can starve a live robot's announcements past its 3 s lease.
  static constexpr std::chrono::seconds kLostIsFinished{10};

  [[nodiscard]] bool finished(std::uint32_t robot,
                              std::chrono::steady_clock::time_point now) const {
    if (finished_.count(robot) != 0) return true;
    auto it = lost_since_.find(robot);
    return it != lost_since_.end() && now >= it->second + kLostIsFinished;
  }

  // When advance_canonical() may next have something to do without a new event.
  [[nodiscard]] std::vector<std::chrono::steady_clock::time_point> canonical_timeouts() const {
    std::vector<std::chrono::steady_clock::time_point> out;
    for (const auto& [robot, since] : lost_since_) out.push_back(since + kLostIsFinished);
    for (const auto& [robot, blocked] : blocked_) {
      out.push_back(blocked.since + options_.canonical_truth_wait);
    }
    return out;
  }

  void on_canonical_request(const station::RequestView& request) {
    {
      std::lock_guard lock(mutex_);
      if (handled_.count(Key{request.robot_id, request.request_id}) != 0) {
        resend_if_lost(Key{request.robot_id, request.request_id});
        return;
      }
    }
    auto it = blocked_.find(request.robot_id);
    if (it != blocked_.end() && it->second.request.request_id == request.request_id) return;
    if (it != blocked_.end()) {
      spdlog::warn("R{} asks #{} while #{} was not answered yet (its deadline passed?)",
                   request.robot_id, request.request_id, it->second.request.request_id);
    }
    blocked_[request.robot_id] = Blocked{request, std::chrono::steady_clock::now()};
  }

  void on_request(const station::RequestView& request) {
    if (canonical_.count(request.robot_id) != 0) {
      on_canonical_request(request);
      return;
    }
    const Key key{request.robot_id, request.request_id};
    if (waiting_.count(key) != 0) return;  // a republished copy; its truth may still come
    {
      std::lock_guard lock(mutex_);
      if (handled_.count(key) != 0) return;
    }
    if (!policy_.wants_truth()) {
      answer(request, nullptr);
    } else if (auto truth = truths_.take(request.robot_id, request.request_id)) {
      answer(request, &*truth);
    } else {
      waiting_[key] = Waiting{request, std::chrono::steady_clock::now() + options_.truth_wait};
    }
  }

  void on_truth(const station::TruthView& truth) {
    if (canonical_.count(truth.robot_id) != 0) {
      truths_.add(truth);
      return;
    }
    const Key key{truth.robot_id, truth.request_id};
    if (auto it = waiting_.find(key); it != waiting_.end()) {
      answer(it->second.request, &truth);
      waiting_.erase(it);
    } else if (policy_.wants_truth()) {
      // The truth normally comes just before its request.
      truths_.add(truth);
    }
  }

  station_link::StationLink& link_;
  station::Policy& policy_;
  const HeadlessOptions& options_;
  util::Wakeup done_;
  std::mutex mutex_;  // counters_ and the policy, shared with the DDS thread
  Counters counters_;
  station::TruthBuffer truths_;
  std::uint64_t wakeups_ = 0;  // of the loop, on its thread only
  std::uint64_t timer_wakeups_ = 0;
  std::map<Key, Waiting> waiting_;
  std::set<Key> handled_;  // answered or left unanswered, under mutex_
  std::deque<Key> handled_order_;
  std::map<Key, std::pair<station::Answer, std::chrono::steady_clock::time_point>> sent_;
  // The canonical order's state, on the loop's thread only.
  struct Blocked {
    station::RequestView request;
    std::chrono::steady_clock::time_point since;
  };
  std::set<std::uint32_t> canonical_;
  std::map<std::uint32_t, Blocked> blocked_;  // robot -> the request it waits on
  std::set<std::uint32_t> finished_;          // said "trials_done"
  std::map<std::uint32_t, std::chrono::steady_clock::time_point> lost_since_;
};

}  // namespace

int run_headless(station_link::StationLink& link, station::Policy& policy,
                 const HeadlessOptions& options) {
  HeadlessTeacher teacher(link, policy, options);
  if (!policy.wants_truth() && options.canonical_robots.empty()) {
    link.set_request_handler([&](const station::RequestView& request) {
      teacher.answer(request, nullptr);
      return true;
    });
  }
  // Sleeps until a sample, a stop, the last answer or the next timeout (no tick): an
  // answer never waits for the loop, and an idle station does not wake at all.
  auto next_summary = std::chrono::steady_clock::now() + options.summary_interval;
  while (!util::StopSignal::requested()) {
    if (options.max_answers > 0 && teacher.answers() >= options.max_answers) break;
    auto due = next_summary;
    if (const auto expiry = teacher.next_expiry(); expiry && *expiry < due) due = *expiry;
    const unsigned ready =
        util::wait_readable({link.event_fd(), util::StopSignal::wake_fd(), teacher.done_fd()},
                            due - std::chrono::steady_clock::now());
    teacher.note_wakeup(ready == 0);
    for (auto& event : link.drain()) teacher.on_event(event);
    teacher.expire_waiting();
    teacher.advance_canonical();
    if (std::chrono::steady_clock::now() >= next_summary) {
      next_summary = std::chrono::steady_clock::now() + options.summary_interval;
      teacher.summary("");
    }
  }
  link.set_request_handler({});
  teacher.summary(" done");
  return 0;
}

}  // namespace cdemo::station_app
