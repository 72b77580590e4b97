// StationLink in this process, with a hand-written robot on another participant.
#include "cdemo/station_link/station_link.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <optional>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

msg::DecisionRequest request(std::uint64_t id) {
  core::DecisionConfig config;
  msg::DecisionRequest r;
  r.robot_id(3);
  r.request_id(id);
  r.point(msg::DECISION_ACTION);
  r.state(dds::to_msg(core::make_open_state(config, 0.1F, 2.0F)));
  r.proposal(dds::to_msg(core::Choice{core::Action::kShoot, -1}));
  r.match_choice(dds::to_msg(core::Choice{}));
  r.deadline_ns(dds::wall_clock_ns() + 10'000'000'000ULL);
  r.mode("demo");
  return r;
}

// Issue 14, "use after return": run_headless clears the handler and returns, and the
// teacher its handler uses goes away. Clearing must wait for a DDS thread still inside
// the old handler, or that thread would use what the caller destroys next.
TEST(StationLink, ClearingTheRequestHandlerWaitsForACallInFlight) {
  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  dds::Participant station_side(options, "station");
  dds::Participant robot_side(options, "robot");
  station_link::StationLink link(station_side, {}, "scripted", 0x40000123U);
  std::atomic<bool> entered{false};
  std::atomic<bool> finished{false};
  link.set_request_handler([&](const station::RequestView& /*request*/) {
    entered = true;
    std::this_thread::sleep_for(300ms);
    finished = true;
    return true;
  });
  dds::Writer<msg::DecisionRequestPubSubType> writer(robot_side, dds::kDecisionRequestTopic,
                                                     dds::kCommandWriterProfile);
  ASSERT_TRUE(test::wait_until([&] { return writer.matched() > 0; }, 10s));
  // From another thread: a write to a reader in the same process may be delivered on
  // the writing thread itself, which would make the call finish before write returns.
  std::thread robot([&] { EXPECT_TRUE(writer.write(request(1))); });
  const bool in_handler = test::wait_until([&] { return entered.load(); }, 10s);
  link.set_request_handler({});
  EXPECT_TRUE(finished.load()) << "set_request_handler returned while the old handler ran";
  robot.join();
  ASSERT_TRUE(in_handler);
  // Without a handler, requests are queued as events again.
  ASSERT_TRUE(writer.write(request(2)));
  EXPECT_TRUE(test::wait_until(
      [&] {
        for (const auto& event : link.drain()) {
          if (std::holds_alternative<station::RequestView>(event)) return true;
        }
        return false;
      },
      10s));
}

// Issue 11: two stations see each other's answers (and not their own), so a request
// answered at one leaves the other's queue.
TEST(StationLink, AStationSeesTheAnswersOfAnotherAndNotItsOwn) {
  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  dds::Participant alice_side(options, "alice");
  dds::Participant bob_side(options, "bob");
  station_link::StationLink alice(alice_side, {}, "alice", 0x40000124U);
  station_link::StationLink bob(bob_side, {}, "bob", 0x40000125U);
  station::Answer answer{3, 77, 5, true, core::Choice{core::Action::kDribble, -1}};
  std::optional<station::FeedbackView> seen;
  ASSERT_TRUE(test::wait_until(
      [&] {
        if (!bob.send(answer).ok()) return false;
        for (const auto& event : alice.drain()) {
          if (const auto* f = std::get_if<station::FeedbackView>(&event)) seen = *f;
        }
        return seen.has_value();
      },
      10s));
  EXPECT_EQ(seen->robot_id, 3U);
  EXPECT_EQ(seen->request_id, 77U);
  EXPECT_TRUE(seen->revise);
  EXPECT_EQ(seen->teacher, "bob");
  std::this_thread::sleep_for(200ms);
  for (const auto& event : bob.drain()) {
    EXPECT_FALSE(std::holds_alternative<station::FeedbackView>(event)) << "its own answer";
  }
}

}  // namespace
}  // namespace cdemo
