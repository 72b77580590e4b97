// The headless station's loop in this process (run_headless over a StationLink), with
// a hand-written robot on another participant: the loop sleeps until something
// happens, and the truth-matching path (the oracle's) answers when the truth comes.
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/station/policy.hpp"
#include "cdemo/station_link/station_link.hpp"
#include "headless.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

constexpr std::uint32_t kRobot = 4;

msg::DecisionRequest request(std::uint64_t id) {
  core::DecisionConfig config;
  msg::DecisionRequest r;
  r.robot_id(kRobot);
  r.request_id(id);
  r.point(msg::DECISION_ACTION);
  r.state(dds::to_msg(core::make_open_state(config, 0.1F, 2.0F)));
  r.proposal(dds::to_msg(core::Choice{core::Action::kShoot, -1}));
  r.match_choice(dds::to_msg(core::Choice{}));
  r.deadline_ns(dds::wall_clock_ns() + 20'000'000'000ULL);
  r.mode("demo");
  return r;
}

msg::WorldTruth truth(std::uint64_t id) {
  msg::WorldTruth t;
  t.robot_id(kRobot);
  t.request_id(id);
  t.scenario("case1");
  t.time_limit_s(180.0F);
  return t;
}

// The robot: writes requests and truths, collects the answers.
struct Robot {
  explicit Robot(dds::Participant& participant)
      : requests(participant, dds::kDecisionRequestTopic, dds::kCommandWriterProfile),
        truths(participant, dds::kWorldTruthTopic, dds::kCommandWriterProfile),
        answers(participant, dds::kTeacherFeedbackTopic, dds::kCommandReaderProfile,
                [this](const msg::TeacherFeedback& f, const auto&) {
                  {
                    std::lock_guard lock(mutex);
                    answered = f.request_id();
                  }
                  changed.notify_all();
                }) {}
  bool wait_answer(std::uint64_t id, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, timeout, [&] { return answered == id; });
  }
  std::optional<std::uint64_t> last_answer() {
    std::lock_guard lock(mutex);
    return answered;
  }

  dds::Writer<msg::DecisionRequestPubSubType> requests;
  dds::Writer<msg::WorldTruthPubSubType> truths;
  std::mutex mutex;
  std::condition_variable changed;
  std::optional<std::uint64_t> answered;
  dds::Reader<msg::TeacherFeedbackPubSubType> answers;
};

// Issue 16: the loop used to wake every 20 ms to look for work. Now it sleeps in poll()
// until a sample, a stop or a timeout of its own (a truth wait, the summary line), so an
// idle station does not wake at all and the truth wakes it to answer.
TEST(HeadlessLoop, SleepsUntilASampleComesAndAnswersWhenTheTruthDoes) {
  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  dds::Participant station_side(options, "station");
  dds::Participant robot_side(options, "robot");
  station_link::StationLink link(station_side, {}, "scripted", 0x40000126U);
  Robot robot(robot_side);
  ASSERT_TRUE(test::wait_until(
      [&] {
        return robot.requests.matched() > 0 && robot.truths.matched() > 0 &&
               robot.answers.matched() > 0;
      },
      10s));

  station::ApproveAfterTruthPolicy policy;
  station_app::HeadlessStats stats;
  station_app::HeadlessOptions headless;
  headless.truth_wait = 20s;  // longer than the test: only the truth makes it answer
  headless.max_answers = 1;
  headless.summary_interval = std::chrono::seconds(60);
  headless.stats = &stats;
  std::thread loop([&] { EXPECT_EQ(station_app::run_headless(link, policy, headless), 0); });

  // Idle: discovery has settled, nothing comes, so the loop sleeps. A 20 ms tick would
  // have woken it about 60 times by now.
  std::this_thread::sleep_for(300ms);  // the loop has started and taken what was queued
  const std::uint64_t before = stats.wakeups.load();
  std::this_thread::sleep_for(1200ms);
  const std::uint64_t idle = stats.wakeups.load() - before;
  EXPECT_LE(idle, 2U) << "wake-ups while idle";
  EXPECT_EQ(stats.timer_wakeups.load(), 0U);

  // The request alone is not answered: the policy waits for its truth ...
  ASSERT_TRUE(robot.requests.write(request(7)));
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(robot.last_answer().has_value());
  // ... and the truth wakes the loop, which answers (and, at max_answers, returns).
  ASSERT_TRUE(robot.truths.write(truth(7)));
  EXPECT_TRUE(robot.wait_answer(7, 10s));
  loop.join();
  EXPECT_EQ(stats.timer_wakeups.load(), 0U) << "it never needed a timeout";
  EXPECT_LE(stats.wakeups.load(), before + idle + 4U);
}

}  // namespace
}  // namespace cdemo
