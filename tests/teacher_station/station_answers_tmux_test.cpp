// Issue 27: what happened after the teacher's answer, in tmux with a real store, a real
// station and a robot-side TeacherDecisionMaker, RobotStatus and TrialResult in this
// process: the answer's result, a situation answered before, and the robot's tallies.
#include "station_tmux.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
using tmux_test::Robot;
using tmux_test::run;
using tmux_test::Session;

bool skip_without_tmux() { return run("command -v tmux").empty(); }

// After an answer the log and the robot row say what came of it: the shot's goal (the
// trial's result), a foul (the robot's status counts one more in the same trial).
TEST(StationAnswers, TheResultOfEachAnswerIsShownOnTheRobotRowAndInTheLog) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  auto shot = s.robot->ask(17);
  ASSERT_TRUE(s.tmux.wait_for("proposal: shoot", 10s)) << s.tmux.screen();
  s.tmux.press("a");
  ASSERT_EQ(shot.wait_for(10s), std::future_status::ready) << s.tmux.screen();
  s.robot->publish_goal();  // trial 1 ends with a goal
  ASSERT_TRUE(s.tmux.wait_for("#17 shoot: goal", 10s)) << s.tmux.screen();
  std::cout << s.tmux.screen();
  ASSERT_TRUE(test::wait_until(
      [&] {
        return s.logged().find("R9 #17 shoot (approved): trial 1 ended: goal in 1:23") !=
               std::string::npos;
      },
      5s))
      << s.logged();

  auto info = Robot::status_info();
  info.trial = 1;
  info.trials_ended = 1;
  info.goals = 1;
  info.last_outcome = "goal";
  info.last_time_s = 83.0F;
  ASSERT_NO_FATAL_FAILURE(s.robot->publish_status(info));
  auto revised = s.robot->ask(18);
  ASSERT_TRUE(s.tmux.wait_for("R9 #18", 10s)) << s.tmux.screen();
  ASSERT_TRUE(s.tmux.wait_for("proposal: shoot", 5s)) << s.tmux.screen();
  s.tmux.press("d");
  ASSERT_EQ(revised.wait_for(10s), std::future_status::ready) << s.tmux.screen();
  info.trial_fouls = 1;  // the dribble touched a defender: the referee put the ball back
  ASSERT_NO_FATAL_FAILURE(s.robot->publish_status(info));
  ASSERT_TRUE(s.tmux.wait_for("#18 dribble: foul", 10s)) << s.tmux.screen();
  std::cout << s.tmux.screen();
  EXPECT_TRUE(test::wait_until(
      [&] {
        return s.logged().find("R9 #18 dribble (your revision): foul, ball replaced") !=
               std::string::npos;
      },
      5s))
      << s.logged();
}

// The robot asks again in a state this teacher answered (after a foul): the station says
// so, in the request pane and the log, before the teacher stores a duplicate.
TEST(StationAnswers, ARequestInAStateAnsweredBeforeIsFlagged) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  ASSERT_NO_FATAL_FAILURE(s.revise(17));
  const auto id = s.robot->live.snapshot().at(0).id;
  auto again = s.robot->ask(18);  // the same state
  const std::string flag = "you answered dribble here before (#" + std::to_string(id);
  ASSERT_TRUE(s.tmux.wait_for(flag, 10s)) << s.tmux.screen();
  std::cout << s.tmux.screen();
  EXPECT_NE(s.logged().find("R9 #18: " + flag), std::string::npos) << s.logged();
  s.tmux.press("a");
  ASSERT_EQ(again.wait_for(10s), std::future_status::ready) << s.tmux.screen();
}

// The robot row's tallies are the robot's own: a station started after three trials (or
// started again) shows 2 of 3 goals, not "no trial ended yet".
TEST(StationAnswers, TheTalliesSurviveARestart) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  auto info = Robot::status_info();
  info.trial = 3;
  info.trials_ended = 3;
  info.goals = 2;
  info.fouls = 1;
  info.last_outcome = "goal";
  info.last_time_s = 83.0F;
  ASSERT_NO_FATAL_FAILURE(s.robot->publish_status(info));
  ASSERT_TRUE(s.tmux.wait_for("goals 2/3, last goal 1:23, fouls 1", 10s)) << s.tmux.screen();
  s.tmux.press("q");
  ASSERT_TRUE(s.tmux.wait_ended(10s)) << s.tmux.screen();
  ASSERT_TRUE(s.tmux.start(s.station_command()));
  ASSERT_TRUE(s.tmux.wait_for("goals 2/3, last goal 1:23, fouls 1", 10s)) << s.tmux.screen();
  std::cout << s.tmux.screen();
  s.tmux.press("q");
  EXPECT_TRUE(s.tmux.wait_ended(10s)) << s.tmux.screen();
}

// Once every robot finished, the station shows the session's summary and stays until q
// (the launcher used to close it 0.2 s after the last robot, the last outcome unseen).
TEST(StationAnswers, WhenEveryRobotFinishedASummaryStaysUntilQ) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  auto info = Robot::status_info();
  info.fsm_state = "trials_done";
  info.trials_ended = 3;
  info.goals = 2;
  info.last_outcome = "out";
  info.last_time_s = 45.0F;
  ASSERT_NO_FATAL_FAILURE(s.robot->publish_status(info));
  ASSERT_TRUE(s.tmux.wait_for("finished their trials", 10s)) << s.tmux.screen();
  const std::string screen = s.tmux.screen();
  std::cout << screen;
  EXPECT_NE(screen.find("goals 2/3, last out 0:45"), std::string::npos) << screen;
  EXPECT_NE(screen.find("q closes the station"), std::string::npos) << screen;
  std::this_thread::sleep_for(1s);
  EXPECT_TRUE(s.tmux.alive());
  s.tmux.press("q");
  EXPECT_TRUE(s.tmux.wait_ended(10s)) << s.tmux.screen();
}

}  // namespace
}  // namespace cdemo
