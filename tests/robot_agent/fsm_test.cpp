#include <gtest/gtest.h>

#include <deque>
#include <opencv2/core.hpp>

#include "cdemo/behavior/dribbling_fsm.hpp"

namespace cdemo::behavior {
namespace {

// --- The transition function, edge by edge ------------------------------------------

StepOutcome ok() { return {}; }
StepOutcome over() {
  StepOutcome o;
  o.trial_over = true;
  return o;
}
StepOutcome lost() {
  StepOutcome o;
  o.ball_lost = true;
  return o;
}

TEST(FsmTransitions, SearchBall) {
  EXPECT_EQ(next_state(FsmState::kSearchBall, ok()), FsmState::kApproachBall);
  StepOutcome not_found;
  not_found.ball_found = false;
  EXPECT_EQ(next_state(FsmState::kSearchBall, not_found), FsmState::kSearchBall);
}

TEST(FsmTransitions, ApproachBall) {
  EXPECT_EQ(next_state(FsmState::kApproachBall, ok()), FsmState::kLineUp);
  EXPECT_EQ(next_state(FsmState::kApproachBall, lost()), FsmState::kSearchBall);
}

TEST(FsmTransitions, LineUp) {
  EXPECT_EQ(next_state(FsmState::kLineUp, ok()), FsmState::kScanFreeSpace);
  EXPECT_EQ(next_state(FsmState::kLineUp, lost()), FsmState::kSearchBall);
}

TEST(FsmTransitions, ScanFreeSpace) {
  EXPECT_EQ(next_state(FsmState::kScanFreeSpace, ok()), FsmState::kSelectAction);
  EXPECT_EQ(next_state(FsmState::kScanFreeSpace, lost()), FsmState::kSearchBall);
}

TEST(FsmTransitions, SelectAction) {
  StepOutcome shoot;
  shoot.action = core::Action::kShoot;
  EXPECT_EQ(next_state(FsmState::kSelectAction, shoot), FsmState::kKick);
  StepOutcome dribble;
  dribble.action = core::Action::kDribble;
  EXPECT_EQ(next_state(FsmState::kSelectAction, dribble), FsmState::kSelectDribbleDirection);
}

TEST(FsmTransitions, SelectDribbleDirectionAndKick) {
  EXPECT_EQ(next_state(FsmState::kSelectDribbleDirection, ok()), FsmState::kKick);
  EXPECT_EQ(next_state(FsmState::kKick, ok()), FsmState::kSearchBall);
}

TEST(FsmTransitions, TrialOverEndsEveryState) {
  for (auto s : {FsmState::kSearchBall, FsmState::kApproachBall, FsmState::kLineUp,
                 FsmState::kScanFreeSpace, FsmState::kSelectAction,
                 FsmState::kSelectDribbleDirection, FsmState::kKick, FsmState::kFinished}) {
    EXPECT_EQ(next_state(s, over()), FsmState::kFinished) << to_string(s);
  }
  EXPECT_EQ(next_state(FsmState::kFinished, ok()), FsmState::kFinished);
}

// --- The FSM's actions over scripted hardware ----------------------------------------
// A scripted body (not the simulator) so that every transition can be forced,
// including ones the simulator makes rare.
class ScriptedRobot : public hardware::Motion,
                      public hardware::Head,
                      public hardware::Camera,
                      public hardware::Localization,
                      public hardware::Referee {
 public:
  std::deque<hardware::SkillResult> script;  // results of the next skills, in order
  std::vector<std::string> calls;
  std::vector<double> kick_bearings;
  double clock = 0.0;
  bool over = false;
  cv::Mat image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 160, 40));  // all green

  hardware::SkillResult next(const std::string& name) {
    calls.push_back(name);
    clock += 1.0;
    if (script.empty()) return {};
    auto r = script.front();
    script.pop_front();
    if (r.trial_over) over = true;
    return r;
  }
  hardware::SkillResult search_ball() override { return next("search"); }
  hardware::SkillResult approach_ball() override { return next("approach"); }
  hardware::SkillResult line_up() override { return next("line_up"); }
  hardware::SkillResult kick(hardware::KickKind kind, double bearing) override {
    kick_bearings.push_back(bearing);
    return next(kind == hardware::KickKind::kStrong ? "kick_strong" : "kick_weak");
  }
  hardware::SkillResult scan(const std::function<void(double, double)>& on_stop) override {
    for (double pan : {-1.0, 0.0, 1.0}) on_stop(pan, 0.35);
    return next("scan");
  }
  const cv::Mat& capture() override { return image; }
  sim::Pose2 estimate_pose() override { return {0.0, 0.0, 0.0}; }
  double elapsed_s() const override { return clock; }
  bool trial_over() const override { return over; }
  hardware::RobotHardware hw() { return {*this, *this, *this, *this, *this}; }
};

// Answers with a fixed action and slot, and records what it was asked.
class FixedDecisions : public DecisionMaker {
 public:
  core::Action action = core::Action::kShoot;
  int slot = 3;
  std::vector<DecisionContext> asked;
  core::Decision decide(const DecisionContext& c) override {
    asked.push_back(c);
    core::Decision d;
    d.point = c.point;
    d.final_choice = {action, c.point == core::DecisionPoint::kDribbleDirection ? slot : -1};
    return d;
  }
};

class FsmActions : public ::testing::Test {
 protected:
  core::DecisionConfig config;
  vision::CameraModel camera;
  FreeSpacePerception perception{camera, config};
  ScriptedRobot robot;
  FixedDecisions decisions;
  FsmConfig fsm_config{};
};

TEST_F(FsmActions, ShootCycleVisitsTheStatesOfFigure5) {
  DribblingFsm fsm(robot.hw(), decisions, perception, fsm_config);
  fsm.reset(0);
  std::vector<FsmState> seen{fsm.state()};
  for (int i = 0; i < 6; ++i) seen.push_back(fsm.step());
  EXPECT_EQ(seen, (std::vector<FsmState>{FsmState::kSearchBall, FsmState::kApproachBall,
                                         FsmState::kLineUp, FsmState::kScanFreeSpace,
                                         FsmState::kSelectAction, FsmState::kKick,
                                         FsmState::kSearchBall}));
  EXPECT_EQ(robot.calls,
            (std::vector<std::string>{"search", "approach", "line_up", "scan", "kick_strong"}));
  ASSERT_EQ(decisions.asked.size(), 1U);
  EXPECT_EQ(decisions.asked[0].point, core::DecisionPoint::kAction);
  EXPECT_EQ(decisions.asked[0].state.slot_dist.size(), 15U);
  // Shot aimed at the goal centre as estimated: the robot at the origin facing +x.
  EXPECT_NEAR(robot.kick_bearings[0], 0.0, 1e-6);
}

TEST_F(FsmActions, DribbleCycleAsksForADirectionAndKicksWeakTowardsIt) {
  decisions.action = core::Action::kDribble;
  decisions.slot = 3;
  DribblingFsm fsm(robot.hw(), decisions, perception, fsm_config);
  fsm.reset(0);
  for (int i = 0; i < 6; ++i) fsm.step();
  EXPECT_EQ(fsm.state(), FsmState::kKick);
  fsm.step();
  ASSERT_EQ(decisions.asked.size(), 2U);
  EXPECT_EQ(decisions.asked[1].point, core::DecisionPoint::kDribbleDirection);
  EXPECT_EQ(decisions.asked[1].offered_slots.size(), 15U);
  EXPECT_NE(decisions.asked[0].request_id, decisions.asked[1].request_id);
  EXPECT_EQ(robot.calls.back(), "kick_weak");
  EXPECT_NEAR(robot.kick_bearings[0], core::SlotFan(15).centre(3), 1e-9);
}

TEST_F(FsmActions, LosingTheBallGoesBackToSearching) {
  hardware::SkillResult lost_ball;
  lost_ball.ball_lost = true;
  robot.script = {{}, lost_ball};  // search ok, approach loses the ball
  DribblingFsm fsm(robot.hw(), decisions, perception, fsm_config);
  fsm.reset(0);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  robot.script = {{}, {}, lost_ball};  // search, approach, line-up loses it
  fsm.step();
  fsm.step();
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  robot.script = {{}, {}, {}, lost_ball};  // ... the scan loses it
  for (int i = 0; i < 3; ++i) fsm.step();
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_TRUE(decisions.asked.empty());
}

TEST_F(FsmActions, SearchRepeatsUntilTheBallIsFound) {
  hardware::SkillResult not_found;
  not_found.ball_lost = true;
  robot.script = {not_found, not_found, {}};
  DribblingFsm fsm(robot.hw(), decisions, perception, fsm_config);
  fsm.reset(0);
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
}

TEST_F(FsmActions, TheRefereeEndsTheTrialAndTimeInStateIsKept) {
  hardware::SkillResult goal;
  goal.trial_over = true;
  robot.script = {{}, {}, {}, {}, goal};
  DribblingFsm fsm(robot.hw(), decisions, perception, fsm_config);
  fsm.reset(0);
  fsm.step();
  EXPECT_DOUBLE_EQ(fsm.time_in_state_s(), 0.0);
  robot.clock += 2.5;
  EXPECT_DOUBLE_EQ(fsm.time_in_state_s(), 2.5);
  fsm.run();
  EXPECT_EQ(fsm.state(), FsmState::kFinished);
  EXPECT_EQ(fsm.decisions().size(), 1U);
}

TEST_F(FsmActions, StepLimitBoundsATrial) {
  hardware::SkillResult not_found;
  not_found.ball_lost = true;
  for (int i = 0; i < 100; ++i) robot.script.push_back(not_found);
  fsm_config.max_steps = 10;
  DribblingFsm fsm(robot.hw(), decisions, perception, fsm_config);
  fsm.reset(0);
  fsm.run();
  EXPECT_EQ(fsm.state(), FsmState::kFinished);
  EXPECT_EQ(fsm.steps(), 10);
}

TEST(FsmConfigTest, RejectsBadValues) {
  FsmConfig c;
  c.max_steps = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.max_steps = 10;
  c.request_nonce = 5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::behavior
