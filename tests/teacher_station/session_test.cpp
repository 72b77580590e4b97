// Demonstration sessions as separate processes on loopback: robot_agent (demo mode),
// teacher_station --auto, corrections_store.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cdemo/formats/json_formats.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

std::string domain() { return std::to_string(test::unique_domain_id()); }

std::unique_ptr<test::ChildProcess> start_store(const test::TempDir& dir, const std::string& tag) {
  return std::make_unique<test::ChildProcess>(
      test::binary("corrections_store/corrections_store"),
      std::vector<std::string>{"--db", dir.file("store.db"), "--domain", domain()},
      dir.file("store-" + tag));
}

std::unique_ptr<test::ChildProcess> start_station(const test::TempDir& dir,
                                                  const std::string& policy,
                                                  std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--auto", policy, "--domain", domain(), "--teacher-id", "scripted"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<test::ChildProcess>(test::binary("teacher_station/teacher_station"), args,
                                              dir.file("station-" + policy));
}

std::unique_ptr<test::ChildProcess> start_robot(const test::TempDir& dir, int robot,
                                                const std::string& mode, int trials,
                                                std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"--scenario",   test::source_path("scenarios/case1.yaml"),
                                "--trials",     std::to_string(trials),
                                "--mode",       mode,
                                "--robot-id",   std::to_string(robot),
                                "--domain",     domain(),
                                "--cache",      dir.file("cache" + std::to_string(robot) + ".json"),
                                "--json",       "--no-plot",
                                "--no-progress"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<test::ChildProcess>(test::binary("robot_agent/app/robot_agent"), args,
                                              dir.file("robot" + std::to_string(robot)));
}

struct Totals {
  int trials = 0;
  int teacher_answers = 0;
  int deadline_fallbacks = 0;
  int decisions = 0;
};

Totals totals(const test::ChildProcess& robot) {
  Totals t;
  const auto json = nlohmann::json::parse(robot.stdout_text());
  for (const auto& trial : json.at("trials")) {
    ++t.trials;
    t.teacher_answers += trial.at("teacher_answers").get<int>();
    t.deadline_fallbacks += trial.at("deadline_fallbacks").get<int>();
    t.decisions += trial.at("decisions").get<int>();
  }
  return t;
}

// The store's live count, as any client sees it.
std::uint32_t live_count_when_settled(std::uint32_t expected) {
  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  dds::Participant participant(options, "observer");
  store_client::StoreStatusMonitor monitor(participant);
  (void)test::wait_until([&] { return monitor.reachable() && monitor.live_count() >= expected; },
                         10s);
  return monitor.live_count();
}

// What the store's database holds once the store has stopped: the durable truth, not
// a status sample that may predate the last submission. Approvals (entries with
// "kind": "approval", docs/store.md "Approvals") are not corrections: counted apart.
std::size_t corrections_in_database(const test::TempDir& dir, std::size_t* approvals = nullptr) {
  test::ChildProcess list(test::binary("corrections_store/corrections_store"),
                          {"--db", dir.file("store.db"), "list", "--json"}, dir.file("list"));
  EXPECT_EQ(list.wait(30s), 0) << list.stderr_text();
  std::size_t corrections = 0;
  std::size_t kept_approvals = 0;
  const auto listed = nlohmann::json::parse(list.stdout_text());  // outlives the loop
  for (const auto& c : listed.at("corrections")) {
    ++(c.contains("kind") ? kept_approvals : corrections);
  }
  if (approvals != nullptr) *approvals = kept_approvals;
  return corrections;
}

// Issue 25: every approval is kept by the store as an approval, and none as a correction.
TEST(DemoSession, ApprovalsAreStoredAsApprovalsNeverAsCorrections) {
  test::TempDir dir;
  auto store = start_store(dir, "1");
  auto station = start_station(dir, "approve-all");
  auto robot = start_robot(dir, 1, "demo", 2);
  ASSERT_EQ(robot->wait(60s), 0) << robot->stderr_text();
  const auto t = totals(*robot);
  EXPECT_EQ(t.trials, 2);
  EXPECT_GT(t.teacher_answers, 0);
  EXPECT_EQ(t.deadline_fallbacks, 0) << robot->stderr_text();
  // The robot waited for the store's acknowledgements before exiting; stop the store
  // and read its file.
  ASSERT_EQ(store->stop(SIGTERM, 10s), 0) << store->stderr_text();
  std::size_t approvals = 0;
  EXPECT_EQ(corrections_in_database(dir, &approvals), 0U);
  EXPECT_EQ(approvals, static_cast<std::size_t>(t.teacher_answers));
}

TEST(DemoSession, TwoRobotsOneTeacherRevisionsReachTheStoreAndEveryRobot) {
  test::TempDir dir;
  auto store = start_store(dir, "1");
  auto station = start_station(dir, "revise-all");
  auto robot1 = start_robot(dir, 1, "demo", 2);
  auto robot2 = start_robot(dir, 2, "demo", 2);
  ASSERT_EQ(robot1->wait(60s), 0) << robot1->stderr_text();
  ASSERT_EQ(robot2->wait(60s), 0) << robot2->stderr_text();
  const auto t1 = totals(*robot1);
  const auto t2 = totals(*robot2);
  EXPECT_EQ(t1.trials, 2);
  EXPECT_EQ(t2.trials, 2);
  EXPECT_EQ(t1.deadline_fallbacks + t2.deadline_fallbacks, 0);
  const int revisions = t1.teacher_answers + t2.teacher_answers;  // revise-all: every answer
  ASSERT_GT(revisions, 0);
  EXPECT_EQ(live_count_when_settled(static_cast<std::uint32_t>(revisions)),
            static_cast<std::uint32_t>(revisions));
  // A third robot joining later gets them all, in its cache.
  auto robot3 = start_robot(dir, 3, "ha+cd", 1);
  ASSERT_EQ(robot3->wait(60s), 0) << robot3->stderr_text();
  core::DecisionConfig config;
  auto cache = formats::read_corrections_file(dir.file("cache3.json"), config);
  ASSERT_TRUE(cache.ok()) << cache.error().message;
  EXPECT_EQ(cache.value().corrections.size(), static_cast<std::size_t>(revisions));
}

TEST(DemoSession, TeacherKilledMidSessionRobotsGoOnAfterTheDeadline) {
  test::TempDir dir;
  auto store = start_store(dir, "1");
  auto station = start_station(dir, "approve-all", {"--silent-after", "1"});
  auto robot = start_robot(dir, 1, "demo", 3, {"--deadline-ms", "400"});
  ASSERT_TRUE(test::wait_until(
      [&] { return station->stderr_text().find("went silent") != std::string::npos; }, 30s))
      << station->stderr_text();
  EXPECT_EQ(station->stop(SIGKILL, 5s), 128 + SIGKILL);
  ASSERT_EQ(robot->wait(90s), 0) << robot->stderr_text();
  const auto t = totals(*robot);
  EXPECT_EQ(t.trials, 3);
  EXPECT_EQ(t.teacher_answers, 1);
  EXPECT_GT(t.deadline_fallbacks, 0);
  EXPECT_EQ(t.teacher_answers + t.deadline_fallbacks, t.decisions);
  EXPECT_NE(robot->stderr_text().find("no teacher answer within 400 ms"), std::string::npos);
}

TEST(DemoSession, StoreDownRobotsGoOnFromTheirCacheAndCatchUpWhenItIsBack) {
  test::TempDir dir;
  auto store = start_store(dir, "1");
  ASSERT_EQ(live_count_when_settled(0), 0U);
  EXPECT_GE(store->stop(SIGKILL, 5s), 0);
  auto station = start_station(dir, "revise-all");
  auto robot = start_robot(dir, 1, "demo", 2, {"--wait-store-ms", "500"});
  // The robot works without a store; its revisions wait in its client.
  ASSERT_TRUE(test::wait_until(
      [&] { return robot->stderr_text().find("working from the cache") != std::string::npos; },
      30s))
      << robot->stderr_text();
  std::this_thread::sleep_for(500ms);
  auto store_again = start_store(dir, "2");
  ASSERT_EQ(robot->wait(60s), 0) << robot->stderr_text();
  const auto t = totals(*robot);
  EXPECT_EQ(t.trials, 2);
  ASSERT_GT(t.teacher_answers, 0);
  EXPECT_EQ(live_count_when_settled(static_cast<std::uint32_t>(t.teacher_answers)),
            static_cast<std::uint32_t>(t.teacher_answers));
}

std::size_t lines_in(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += line.empty() ? 0 : 1;
  return n;
}

// The robot's outbox (issue 14): a robot taught while the store is down exits with
// its revisions on disk; restarted with the store up, it delivers each exactly once,
// also when it runs again with a journal that missed the store's acknowledgements.
TEST(DemoSession, RevisionsTaughtWhileTheStoreIsDownReachItExactlyOnceAfterARestart) {
  test::TempDir dir;
  auto station = start_station(dir, "revise-all");
  const std::vector<std::string> outbox{"--outbox", dir.file("outbox1.jsonl"), "--wait-store-ms",
                                        "300"};
  auto away = start_robot(dir, 1, "demo", 1, outbox);
  ASSERT_EQ(away->wait(90s), 0) << away->stderr_text();
  const int taught_away = totals(*away).teacher_answers;
  ASSERT_GT(taught_away, 0);
  EXPECT_NE(away->stderr_text().find("kept in " + dir.file("outbox1.jsonl")), std::string::npos)
      << away->stderr_text();
  EXPECT_EQ(lines_in(dir.file("outbox1.jsonl")), static_cast<std::size_t>(taught_away));
  std::filesystem::copy_file(dir.file("outbox1.jsonl"), dir.file("outbox_at_exit.jsonl"));

  auto store = start_store(dir, "1");
  auto back = start_robot(dir, 1, "demo", 1, outbox);
  ASSERT_EQ(back->wait(90s), 0) << back->stderr_text();
  const int taught_back = totals(*back).teacher_answers;
  EXPECT_NE(back->stderr_text().find(std::to_string(taught_away) +
                                     " corrections pending from earlier runs"),
            std::string::npos)
      << back->stderr_text();
  EXPECT_EQ(back->stderr_text().find("not yet acknowledged"), std::string::npos)
      << back->stderr_text();
  {
    auto journal = store_client::Outbox::open(dir.file("outbox1.jsonl"), core::DecisionConfig{});
    ASSERT_TRUE(journal.ok()) << journal.error().message;
    EXPECT_EQ(journal.value().pending_count(), 0U) << "acknowledged entries left the outbox";
  }

  // A run that died after the store committed but before its journal said so.
  std::filesystem::copy_file(dir.file("outbox_at_exit.jsonl"), dir.file("outbox1.jsonl"),
                             std::filesystem::copy_options::overwrite_existing);
  auto resubmit = start_robot(dir, 1, "demo", 1, outbox);
  ASSERT_EQ(resubmit->wait(90s), 0) << resubmit->stderr_text();
  const int taught_last = totals(*resubmit).teacher_answers;
  ASSERT_EQ(store->stop(SIGTERM, 10s), 0) << store->stderr_text();
  EXPECT_EQ(corrections_in_database(dir),
            static_cast<std::size_t>(taught_away + taught_back + taught_last));
}

// Issue 26: an outbox is delivered in every mode (it was resubmitted in demo/ask only:
// the same robot restarted in ha+cd delivered 0 of 8 and said nothing), and a robot
// has one by default (beside its cache), so that one run by hand keeps what the store
// did not acknowledge. Robot 1 uses the default outbox and comes back in ha+cd; robot 2
// an explicit one and comes back in ha, which needs no DDS otherwise.
TEST(DemoSession, AnOutboxIsKeptByDefaultAndDeliveredInEveryMode) {
  test::TempDir dir;
  auto station = start_station(dir, "revise-all");
  const std::vector<std::string> quick{"--wait-store-ms", "300"};
  std::vector<std::string> explicit_outbox{"--outbox", dir.file("explicit2.jsonl")};
  explicit_outbox.insert(explicit_outbox.end(), quick.begin(), quick.end());
  auto away1 = start_robot(dir, 1, "demo", 1, quick);
  auto away2 = start_robot(dir, 2, "demo", 1, explicit_outbox);
  ASSERT_EQ(away1->wait(90s), 0) << away1->stderr_text();
  ASSERT_EQ(away2->wait(90s), 0) << away2->stderr_text();
  const int taught1 = totals(*away1).teacher_answers;
  const int taught2 = totals(*away2).teacher_answers;
  ASSERT_GT(taught1 + taught2, 0);
  const std::string default_outbox = dir.file("robot1_outbox.jsonl");
  EXPECT_NE(away1->stderr_text().find("kept in " + default_outbox), std::string::npos)
      << away1->stderr_text();
  EXPECT_EQ(lines_in(default_outbox), static_cast<std::size_t>(taught1));
  (void)station->terminate(5s);

  auto store = start_store(dir, "1");
  auto back1 = start_robot(dir, 1, "ha+cd", 1, quick);
  auto back2 = start_robot(dir, 2, "ha", 1, explicit_outbox);
  ASSERT_EQ(back1->wait(90s), 0) << back1->stderr_text();
  ASSERT_EQ(back2->wait(90s), 0) << back2->stderr_text();
  for (const auto* back : {back1.get(), back2.get()}) {
    EXPECT_NE(back->stderr_text().find("delivering them"), std::string::npos)
        << back->stderr_text();
    EXPECT_EQ(back->stderr_text().find("not yet acknowledged"), std::string::npos)
        << back->stderr_text();
  }
  for (const auto& path : {default_outbox, dir.file("explicit2.jsonl")}) {
    auto journal = store_client::Outbox::open(path, core::DecisionConfig{});
    ASSERT_TRUE(journal.ok()) << journal.error().message;
    EXPECT_EQ(journal.value().pending_count(), 0U) << path;
  }
  ASSERT_EQ(store->stop(SIGTERM, 10s), 0) << store->stderr_text();
  EXPECT_EQ(corrections_in_database(dir), static_cast<std::size_t>(taught1 + taught2));
}

// `robot_agent status` once; returns its exit code and what it printed.
std::pair<int, std::string> robot_status(const test::TempDir& dir, const std::string& tag) {
  test::ChildProcess status(test::binary("robot_agent/app/robot_agent"),
                            {"status", "--robot-id", "1", "--timeout", "3", "--domain", domain()},
                            dir.file("status-" + tag));
  const int code = status.wait(30s);
  return {code, status.stdout_text()};
}

// Issue 14: a robot reports what it has not had acknowledged, and `robot_agent status`
// flags revisions at risk (pending, no store) for monitoring: exit 1, then 0 once a
// store has them; 2 with no robot on the domain.
TEST(DemoSession, TheStatusCommandShowsPendingRevisionsAndFlagsThemAtRisk) {
  test::TempDir dir;
  EXPECT_EQ(robot_status(dir, "none").first, 2);
  auto station = start_station(dir, "revise-all");
  auto robot = start_robot(dir, 1, "demo", 100000, {"--wait-store-ms", "300"});
  std::pair<int, std::string> seen;
  ASSERT_TRUE(test::wait_until(
      [&] {
        seen = robot_status(dir, "away");
        return seen.first == 1;
      },
      60s))
      << seen.first << ": " << seen.second << robot->stderr_text();
  EXPECT_NE(seen.second.find("AT RISK"), std::string::npos) << seen.second;
  EXPECT_NE(seen.second.find("store unreachable"), std::string::npos) << seen.second;
  EXPECT_EQ(seen.second.find(" 0 pending"), std::string::npos) << seen.second;

  auto store = start_store(dir, "1");
  ASSERT_TRUE(test::wait_until(
      [&] {
        seen = robot_status(dir, "back");
        return seen.first == 0 && seen.second.find(", 0 pending") != std::string::npos;
      },
      60s))
      << seen.first << ": " << seen.second << robot->stderr_text();
  EXPECT_NE(seen.second.find("store reachable"), std::string::npos) << seen.second;
  // 130: a run cut short by a signal (it wrote its results and left cleanly).
  EXPECT_EQ(robot->stop(SIGTERM, 20s), 130) << robot->stderr_text();
  EXPECT_EQ(store->stop(SIGTERM, 10s), 0) << store->stderr_text();
}

}  // namespace
}  // namespace cdemo
