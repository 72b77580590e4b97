// The ncurses station driven in tmux: real terminals of 80x24 and 160x48, real
// keystrokes, a real robot-side TeacherDecisionMaker in this process (which republishes
// its pending request), a real RobotStatus and TrialResult, and a real corrections store.
#include "station_tmux.hpp"

#include <initializer_list>

#include "cdemo/session/session.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
using tmux_test::expect_field_view;
using tmux_test::expect_fits;
using tmux_test::Robot;
using tmux_test::run;
using tmux_test::Tmux;

void show(const std::string& what, int width, int height, const std::string& screen) {
  std::cout << "---- " << width << "x" << height << ": " << what << " ----\n" << screen << "----\n";
}

void revise_to_dribble(Tmux& tmux, Robot& robot, std::uint64_t counter, int width, int height) {
  auto pending = robot.ask(counter);
  const std::string name = "R9 #" + std::to_string(counter);
  ASSERT_TRUE(tmux.wait_for(name, 10s)) << tmux.screen();
  ASSERT_TRUE(tmux.wait_for("proposal: shoot", 5s)) << tmux.screen();
  tmux.keys("d");  // revise: dribble instead of shoot
  ASSERT_EQ(pending.wait_for(10s), std::future_status::ready) << tmux.screen();
  const auto decision = pending.get();
  EXPECT_EQ(decision.source, core::DecisionSource::kTeacher) << decision.reason;
  EXPECT_EQ(decision.final_choice.action, core::Action::kDribble);
  (void)width;
  (void)height;
}

class StationInTmux : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(StationInTmux, ShowsTheSituationTheOutcomeAndTheHistoryAndNeverLosesARequest) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  const auto [width, height] = GetParam();
  test::TempDir dir;
  const int domain_id = test::unique_domain_id();
  const std::string domain = std::to_string(domain_id);
  test::ChildProcess store(test::binary("corrections_store/corrections_store"),
                           {"--db", dir.file("store.db"), "--domain", domain}, dir.file("store"));
  Tmux tmux(width, height);
  const std::string station = test::binary("teacher_station/teacher_station") + " --domain " +
                              domain + " --teacher-id alice --log-file " + dir.file("station.log");
  ASSERT_TRUE(tmux.start(station));
  ASSERT_TRUE(tmux.wait_for("cdemo teacher | alice", 10s)) << tmux.screen();

  Robot robot(domain_id);
  ASSERT_TRUE(test::wait_until([&] { return robot.maker.teachers_matched() > 0; }, 10s));
  ASSERT_TRUE(robot.client.wait_for_store(10s));
  robot.publish_status();
  ASSERT_TRUE(tmux.wait_for("select_action", 10s)) << tmux.screen();

  // The situation: field view, fan, the reason and the tau line.
  auto first = robot.ask(17);
  ASSERT_TRUE(tmux.wait_for("R9 #17", 10s)) << tmux.screen();
  ASSERT_TRUE(tmux.wait_for("proposal: shoot", 5s)) << tmux.screen();
  const std::string shown = tmux.screen();
  show("a pending request", width, height, shown);
  expect_fits(shown, width, height);
  expect_field_view(shown);
  EXPECT_NE(shown.find("why: "), std::string::npos) << shown;
  EXPECT_NE(shown.find("goal slots free"), std::string::npos) << shown;
  EXPECT_NE(shown.find("tau 0.90"), std::string::npos) << shown;
  EXPECT_NE(shown.find("? help"), std::string::npos) << shown;
  EXPECT_NE(shown.find("q quit"), std::string::npos) << shown;
  tmux.keys("d");
  ASSERT_EQ(first.wait_for(10s), std::future_status::ready) << tmux.screen();
  EXPECT_EQ(first.get().final_choice.action, core::Action::kDribble);
  ASSERT_NO_FATAL_FAILURE(revise_to_dribble(tmux, robot, 18, width, height));
  ASSERT_TRUE(robot.client.wait_idle(10s));
  ASSERT_TRUE(test::wait_until([&] { return robot.live.size() == 2; }, 10s));

  // An outcome appears.
  robot.publish_goal();
  ASSERT_TRUE(tmux.wait_for("goals 1/1", 10s)) << tmux.screen();

  // The history: retract the older of the two corrections.
  ASSERT_TRUE(tmux.wait_for("rev 2", 10s)) << tmux.screen();
  auto ids = robot.live.snapshot();
  ASSERT_EQ(ids.size(), 2U);
  const auto older = std::min(ids[0].id, ids[1].id);
  const auto newer = std::max(ids[0].id, ids[1].id);
  tmux.keys("h");
  ASSERT_TRUE(tmux.wait_for("HISTORY:", 5s)) << tmux.screen();
  tmux.press("k");
  tmux.press("x");
  ASSERT_TRUE(test::wait_until([&] { return robot.live.size() == 1; }, 10s)) << tmux.screen();
  EXPECT_EQ(robot.live.snapshot().at(0).id, newer);
  ASSERT_TRUE(tmux.wait_for("retracted", 10s)) << tmux.screen();
  const std::string history = tmux.screen();
  show("the history after retracting the older correction", width, height, history);
  EXPECT_NE(history.find("#" + std::to_string(older)), std::string::npos) << history;
  tmux.keys("r");  // redo: the retracted correction is stored again, as a new one
  ASSERT_TRUE(test::wait_until([&] { return robot.live.size() == 2; }, 10s)) << tmux.screen();
  ASSERT_TRUE(tmux.wait_for("stored again as", 10s)) << tmux.screen();
  tmux.keys("h");
  ASSERT_TRUE(tmux.wait_gone("HISTORY:", 5s)) << tmux.screen();

  // A dribble direction: the fan shows every slot, the proposal and the cursor.
  auto direction = robot.ask_direction(20);
  ASSERT_TRUE(tmux.wait_for("R9 #20", 10s)) << tmux.screen();
  ASSERT_TRUE(tmux.wait_for("proposal: slot", 5s)) << tmux.screen();
  tmux.press("Left");
  tmux.press("Left");
  ASSERT_TRUE(tmux.wait_for("Enter revises", 5s)) << tmux.screen();
  const std::string fan = tmux.screen();
  show("a dribble-direction request, cursor moved", width, height, fan);
  expect_fits(fan, width, height);
  EXPECT_NE(fan.find("P"), std::string::npos) << fan;
  EXPECT_NE(fan.find("^"), std::string::npos) << fan;
  tmux.keys("Enter");
  ASSERT_EQ(direction.wait_for(10s), std::future_status::ready) << tmux.screen();
  const auto turned = direction.get();
  EXPECT_EQ(turned.source, core::DecisionSource::kTeacher) << turned.reason;
  EXPECT_NE(turned.final_choice.slot, turned.hand_coded.slot);

  // Quit asks first while a request is pending.
  auto third = robot.ask(19);
  ASSERT_TRUE(tmux.wait_for("R9 #19", 10s)) << tmux.screen();
  tmux.keys("q");
  ASSERT_TRUE(tmux.wait_for("Quit anyway?", 5s)) << tmux.screen();
  show("the quit confirmation", width, height, tmux.screen());
  tmux.keys("y");
  ASSERT_TRUE(tmux.wait_ended(10s)) << tmux.screen();

  // A station started again while the robot still waits shows the pending request.
  ASSERT_TRUE(tmux.start(station));
  ASSERT_TRUE(tmux.wait_for("R9 #19", 10s)) << tmux.screen();
  show("a restarted station with the request still pending", width, height, tmux.screen());
  std::this_thread::sleep_for(300ms);  // its feedback writer matches the robot's reader
  tmux.keys("a");
  ASSERT_EQ(third.wait_for(10s), std::future_status::ready) << tmux.screen();
  EXPECT_EQ(third.get().source, core::DecisionSource::kTeacher);
  ASSERT_TRUE(tmux.wait_for("0 pending", 5s)) << tmux.screen();
  tmux.keys("q");  // nothing pending: quits at once
  EXPECT_TRUE(tmux.wait_ended(10s)) << tmux.screen();

  // The log file holds every decision, with the short request numbers.
  std::ifstream log(dir.file("station.log"));
  const std::string logged((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(logged.find("R9 #17 action: revise to dribble"), std::string::npos) << logged;
  EXPECT_NE(logged.find("R9 #19 action: approve"), std::string::npos) << logged;
  EXPECT_NE(logged.find("retracting correction " + std::to_string(older)), std::string::npos)
      << logged;
  EXPECT_NE(logged.find("redo: correction " + std::to_string(older) + " stored again"),
            std::string::npos)
      << logged;
}

// Issue 16: the screen loop used to look for samples only between 50 ms waits for a
// key. It now sleeps in poll() on the terminal and the link, so with a redraw timer far
// longer than the test a request still shows at once and a key answers it at once.
// Teacher bob's station on `domain`, with no redraw timer to speak of: only samples and
// keys wake its screen.
std::string quiet_station(int domain, const std::string& log_file) {
  return test::binary("teacher_station/teacher_station") + " --domain " + std::to_string(domain) +
         " --teacher-id bob --idle-redraw-ms 60000 --log-file " + log_file;
}

// The robot asks each request in turn and the teacher approves it as soon as it shows.
void approve_in_turn(Tmux& tmux, Robot& robot, std::initializer_list<std::uint64_t> counters) {
  ASSERT_TRUE(test::wait_until([&] { return robot.maker.teachers_matched() > 0; }, 15s));
  std::this_thread::sleep_for(500ms);  // its feedback writer matches the robot's reader
  for (const std::uint64_t counter : counters) {
    auto pending = robot.ask(counter);
    // Both bounds are far below the 60 s redraw timer and far above a loaded machine's
    // delays: a loop that did not wake on the sample would show it only after 60 s.
    ASSERT_TRUE(tmux.wait_for("R9 #" + std::to_string(counter), 15s)) << tmux.screen();
    ASSERT_TRUE(tmux.wait_for("proposal: shoot", 5s)) << tmux.screen();
    tmux.keys("a");
    ASSERT_EQ(pending.wait_for(15s), std::future_status::ready) << tmux.screen();
    EXPECT_EQ(pending.get().source, core::DecisionSource::kTeacher);
  }
}

TEST(StationInTmuxLoop, ShowsARequestAndSendsTheAnswerWithoutWaitingForTheRedrawTimer) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  test::TempDir dir;
  const int domain_id = test::unique_domain_id();
  Tmux tmux(80, 24);
  ASSERT_TRUE(tmux.start(quiet_station(domain_id, dir.file("station.log"))));
  ASSERT_TRUE(tmux.wait_for("cdemo teacher | bob", 10s)) << tmux.screen();
  Robot robot(domain_id);
  ASSERT_NO_FATAL_FAILURE(approve_in_turn(tmux, robot, {31U, 32U}));
  ASSERT_TRUE(tmux.wait_for("0 pending", 5s)) << tmux.screen();
  tmux.keys("q");
  EXPECT_TRUE(tmux.wait_ended(10s)) << tmux.screen();
  std::ifstream log(dir.file("station.log"));
  const std::string logged((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(logged.find("R9 #31 action: approve"), std::string::npos) << logged;
  EXPECT_NE(logged.find("screen loop: "), std::string::npos) << logged;
}

// ncurses flushes after every cursor move until the screen has been resumed once
// (curses_ui.cpp, leave_initial_state): a frame of the request pane went out in about 60
// write()s, each a packet over SSH. Counted with strace: the writes to the terminal,
// against the frames the station says it drew (one per wake-up, plus the first).
TEST(StationInTmuxLoop, AFrameGoesToTheTerminalInAFewWrites) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  if (run("command -v strace").empty()) GTEST_SKIP() << "strace is not installed";
  test::TempDir dir;
  const int domain_id = test::unique_domain_id();
  Tmux tmux(80, 24);
  ASSERT_TRUE(tmux.start("strace -qq -e trace=write -o " + dir.file("writes.trace") + " " +
                         quiet_station(domain_id, dir.file("station.log"))));
  ASSERT_TRUE(tmux.wait_for("cdemo teacher | bob", 15s)) << tmux.screen();
  Robot robot(domain_id);
  ASSERT_NO_FATAL_FAILURE(approve_in_turn(tmux, robot, {41U, 42U, 43U}));
  ASSERT_TRUE(tmux.wait_for("0 pending", 5s)) << tmux.screen();
  tmux.keys("q");
  ASSERT_TRUE(tmux.wait_ended(15s)) << tmux.screen();
  std::ifstream log(dir.file("station.log"));
  const std::string logged((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  const auto at = logged.find("screen loop: ");
  ASSERT_NE(at, std::string::npos) << logged;
  const int frames = 1 + std::stoi(logged.substr(at + std::string("screen loop: ").size()));
  std::ifstream trace(dir.file("writes.trace"));
  int writes = 0;
  for (std::string line; std::getline(trace, line);) {
    if (line.rfind("write(1,", 0) == 0) ++writes;
  }
  // A frame is one write, two when it is larger than ncurses' buffer; the exit adds a few.
  std::cout << writes << " writes to the terminal for " << frames << " frames\n";
  EXPECT_GT(writes, 0);
  EXPECT_LE(writes, 3 * frames + 8) << writes << " writes for " << frames << " frames";
}

INSTANTIATE_TEST_SUITE_P(Sizes, StationInTmux,
                         ::testing::Values(std::pair{80, 24}, std::pair{160, 48}),
                         [](const auto& info) {
                           return std::to_string(info.param.first) + "x" +
                                  std::to_string(info.param.second);
                         });

// Issue 25: a station run by a person records the session (--session): each request
// once, each answer with its verdict, choice, teacher and time taken, and the trial
// outcomes. Seen failing with StationLink not recording answers sent with send().
TEST(StationInTmuxLoop, APersonsSessionIsRecorded) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  test::TempDir dir;
  const int domain_id = test::unique_domain_id();
  const std::string file = dir.file("session.jsonl");
  Tmux tmux(80, 24);
  ASSERT_TRUE(tmux.start(quiet_station(domain_id, dir.file("station.log")) + " --session " + file));
  ASSERT_TRUE(tmux.wait_for("cdemo teacher | bob", 10s)) << tmux.screen();
  Robot robot(domain_id);
  ASSERT_NO_FATAL_FAILURE(approve_in_turn(tmux, robot, {51U}));
  ASSERT_NO_FATAL_FAILURE(revise_to_dribble(tmux, robot, 52U, 80, 24));
  robot.publish_goal();
  ASSERT_TRUE(tmux.wait_for("0 pending", 5s)) << tmux.screen();
  ASSERT_TRUE(test::wait_until(
      [&] {
        std::ifstream in(file);
        const std::string text((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
        return text.find("\"type\":\"trial\"") != std::string::npos;
      },
      10s));
  tmux.keys("q");
  ASSERT_TRUE(tmux.wait_ended(10s)) << tmux.screen();
  const core::DecisionConfig config;
  auto recorded = session::read(file, config);
  ASSERT_TRUE(recorded) << recorded.error().message;
  const auto& s = recorded.value();
  EXPECT_EQ(s.header["program"], "person");
  EXPECT_EQ(s.header["teacher"], "bob");
  ASSERT_EQ(s.requests.size(), 2U);
  ASSERT_EQ(s.answers.size(), 2U);
  EXPECT_FALSE(s.answers[0].revise);
  EXPECT_EQ(s.answers[0].choice.action, core::Action::kShoot);  // the proposal, approved
  EXPECT_TRUE(s.answers[1].revise);
  EXPECT_EQ(s.answers[1].choice.action, core::Action::kDribble);
  for (const auto& a : s.answers) {
    EXPECT_EQ(a.teacher, "bob");
    EXPECT_GT(a.taken_s, 0.0);
    EXPECT_LT(a.taken_s, 60.0);
  }
  ASSERT_EQ(s.trials.size(), 1U);
  EXPECT_EQ(s.trials[0].outcome, "goal");
  EXPECT_EQ(session::corrections_taught(s).size(), 1U);
}

}  // namespace
}  // namespace cdemo
