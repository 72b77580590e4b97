#include <gtest/gtest.h>

#include <cmath>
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
  StepOutcome far;
  far.ball_far = true;
  EXPECT_EQ(next_state(FsmState::kLineUp, far), FsmState::kApproachBall);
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
// including ones the simulator makes rare. It keeps the true ball in its own frame and
// draws it into the camera images with the camera model, so that the FSM has to find
// it through the ball detector; motions move the ball exactly as commanded.
class ScriptedRobot : public hardware::Motion,
                      public hardware::Head,
                      public hardware::Camera,
                      public hardware::Localization,
                      public hardware::Referee {
 public:
  std::deque<hardware::SkillResult> script;  // results of the next motions, in order
  std::vector<std::string> calls;
  std::vector<double> kick_bearings;
  std::vector<geometry::Vec2> kick_balls;
  std::vector<geometry::Vec2> line_up_balls;
  std::vector<geometry::Pose2> walk_targets;
  double clock = 0.0;
  bool over = false;
  geometry::Vec2 ball{1.0, 0.0};  // the true ball, robot frame
  bool ball_visible = true;
  double head_pan = 0.0;
  double head_tilt = 0.0;
  vision::CameraModel top{vision::nao_top_camera()};
  vision::CameraModel bottom{vision::nao_bottom_camera()};
  cv::Mat image;

  hardware::SkillResult next(const std::string& name, const geometry::Pose2& motion = {}) {
    calls.push_back(name);
    clock += 1.0;
    hardware::SkillResult r;
    if (!script.empty()) {
      r = script.front();
      script.pop_front();
    }
    if (r.trial_over) over = true;
    ball = geometry::to_local(motion, ball);
    r.odometry = motion;
    return r;
  }
  hardware::SkillResult walk_to(const geometry::Pose2& target) override {
    walk_targets.push_back(target);
    return next("walk", target);
  }
  hardware::SkillResult turn(double angle) override {
    return next("turn", geometry::Pose2{0.0, 0.0, angle});
  }
  hardware::SkillResult line_up(const geometry::Vec2& believed) override {
    line_up_balls.push_back(believed);
    return next("line_up", geometry::Pose2{believed.x() - 0.2, believed.y(), 0.0});
  }
  hardware::SkillResult kick(hardware::KickKind kind, double bearing,
                             const geometry::Vec2& believed) override {
    kick_bearings.push_back(bearing);
    kick_balls.push_back(believed);
    auto r = next(kind == hardware::KickKind::kStrong ? "kick_strong" : "kick_weak");
    r.ball_lost = true;
    return r;
  }
  hardware::SkillResult scan(const std::function<void(double, double)>& on_stop) override {
    for (double pan : {-1.0, 0.0, 1.0}) on_stop(pan, 0.35);
    return next("scan");
  }
  hardware::SkillResult look(double pan, double tilt) override {
    head_pan = pan;
    head_tilt = tilt;
    calls.push_back("look");
    return {};
  }
  const cv::Mat& capture(hardware::CameraId camera) override {
    image.create(480, 640, CV_8UC3);
    image.setTo(cv::Scalar(50, 150, 45));  // carpet
    if (ball_visible) {
      const auto& model = camera == hardware::CameraId::kTop ? top : bottom;
      draw_ball(model, model.pose_in_robot_frame(head_pan, head_tilt));
    }
    return image;
  }
  geometry::Pose2 estimate_pose() override { return {0.0, 0.0, 0.0}; }
  double elapsed_s() const override { return clock; }
  bool trial_over() const override { return over; }
  hardware::RobotHardware hw() { return {*this, *this, *this, *this, *this}; }

 private:
  // An orange disc of the ball's apparent radius at its projected centre.
  void draw_ball(const vision::CameraModel& model, const vision::CameraPose& pose) {
    const Eigen::Vector3d centre(ball.x(), ball.y(), geometry::kBallRadius);
    const auto pixel = model.project_unbounded(pose, centre, 0.05);
    if (!pixel) return;
    const double depth = (pose.world_from_optical.transpose() * (centre - pose.position)).z();
    const double radius = model.fx() * geometry::kBallRadius / depth;
    for (int v = std::max(0, static_cast<int>(pixel->y() - radius));
         v < std::min(480, static_cast<int>(pixel->y() + radius) + 1); ++v) {
      for (int u = std::max(0, static_cast<int>(pixel->x() - radius));
           u < std::min(640, static_cast<int>(pixel->x() + radius) + 1); ++u) {
        if (std::hypot(u + 0.5 - pixel->x(), v + 0.5 - pixel->y()) > radius) continue;
        auto* p = image.ptr<std::uint8_t>(v) + 3 * u;
        p[0] = 0;
        p[1] = 110;
        p[2] = 250;
      }
    }
  }
};

// Answers with a fixed action and slot, and records what it was asked.
class FixedDecisions : public DecisionMaker {
 public:
  core::Action action = core::Action::kShoot;
  int slot = 3;
  int fouls_reported = 0;
  std::vector<DecisionContext> asked;
  core::Decision decide(const DecisionContext& c) override {
    asked.push_back(c);
    core::Decision d;
    d.point = c.point;
    d.final_choice = {action, c.point == core::DecisionPoint::kDribbleDirection ? slot : -1};
    return d;
  }
  void on_foul(std::uint32_t /*trial*/) override { ++fouls_reported; }
};

std::vector<std::string> without_looks(const std::vector<std::string>& calls) {
  std::vector<std::string> out;
  for (const auto& c : calls)
    if (c != "look") out.push_back(c);
  return out;
}

class FsmActions : public ::testing::Test {
 protected:
  core::DecisionConfig config;
  vision::CameraModel camera;
  FreeSpacePerception perception{camera, config};
  BallPerception ball{vision::CameraModel(vision::nao_top_camera()),
                      vision::CameraModel(vision::nao_bottom_camera())};
  ScriptedRobot robot;
  FixedDecisions decisions;
  FsmConfig fsm_config{};

  DribblingFsm make_fsm() {
    return DribblingFsm(robot.hw(), decisions, perception, ball, fsm_config);
  }
};

TEST_F(FsmActions, ShootCycleVisitsTheStatesOfFigure5) {
  auto fsm = make_fsm();
  fsm.reset(0);
  std::vector<FsmState> seen{fsm.state()};
  for (int i = 0; i < 6; ++i) seen.push_back(fsm.step());
  EXPECT_EQ(seen, (std::vector<FsmState>{FsmState::kSearchBall, FsmState::kApproachBall,
                                         FsmState::kLineUp, FsmState::kScanFreeSpace,
                                         FsmState::kSelectAction, FsmState::kKick,
                                         FsmState::kSearchBall}));
  EXPECT_EQ(without_looks(robot.calls),
            (std::vector<std::string>{"walk", "line_up", "scan", "kick_strong"}));
  ASSERT_EQ(decisions.asked.size(), 1U);
  EXPECT_EQ(decisions.asked[0].point, core::DecisionPoint::kAction);
  EXPECT_EQ(decisions.asked[0].state.slot_dist.size(), 15U);
  // Shot aimed at the goal centre as estimated: the robot at the origin facing +x.
  EXPECT_NEAR(robot.kick_bearings[0], 0.0, 1e-6);
}

TEST_F(FsmActions, ApproachesAndLinesUpOnTheEstimatedBall) {
  robot.ball = geometry::Vec2(1.2, 0.4);
  auto fsm = make_fsm();
  fsm.reset(0);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);  // found on the first head stop
  ASSERT_TRUE(fsm.ball_estimate().has_value());
  EXPECT_NEAR(fsm.ball_estimate()->position.x(), 1.2, 0.03);
  EXPECT_NEAR(fsm.ball_estimate()->position.y(), 0.4, 0.03);
  EXPECT_EQ(fsm.step(), FsmState::kLineUp);
  // The walk ends 0.2 m behind the estimated ball, facing it.
  ASSERT_EQ(robot.walk_targets.size(), 1U);
  const double bearing = std::atan2(0.4, 1.2);
  EXPECT_NEAR(robot.walk_targets[0].heading, bearing, 0.03);
  EXPECT_NEAR(std::hypot(1.2 - robot.walk_targets[0].x, 0.4 - robot.walk_targets[0].y), 0.2, 0.03);
  EXPECT_EQ(fsm.step(), FsmState::kScanFreeSpace);
  // The line-up got the belief refreshed by the look at the ball, close to the truth,
  // which is now about at the kicking spot.
  ASSERT_EQ(robot.line_up_balls.size(), 1U);
  EXPECT_NEAR(robot.line_up_balls[0].x(), 0.2, 0.03);
  EXPECT_NEAR(robot.line_up_balls[0].y(), 0.0, 0.03);
  EXPECT_NEAR(robot.ball.x(), 0.2, 0.01);
  EXPECT_NEAR(robot.ball.y(), 0.0, 0.01);
  for (int i = 0; i < 3; ++i) fsm.step();  // scan, select, kick
  ASSERT_EQ(robot.kick_balls.size(), 1U);
  EXPECT_NEAR(robot.kick_balls[0].x(), 0.2, 0.01);
  EXPECT_FALSE(fsm.ball_estimate().has_value());  // kicked: to be found again
}

TEST_F(FsmActions, DribbleCycleAsksForADirectionAndKicksWeakTowardsIt) {
  decisions.action = core::Action::kDribble;
  decisions.slot = 3;
  auto fsm = make_fsm();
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

TEST_F(FsmActions, AFoulDuringTheKickIsReportedToTheDecisionMaker) {
  hardware::SkillResult fouled;
  fouled.foul = true;
  fouled.ball_lost = true;
  robot.script = {{}, {}, {}, fouled};  // walk, line-up, scan, kick
  auto fsm = make_fsm();
  fsm.reset(0);
  for (int i = 0; i < 6; ++i) fsm.step();
  EXPECT_EQ(without_looks(robot.calls).back(), "kick_strong");
  EXPECT_EQ(decisions.fouls_reported, 1);
}

TEST_F(FsmActions, LosingTheBallGoesBackToSearching) {
  hardware::SkillResult lost_ball;
  lost_ball.ball_lost = true;
  robot.script = {lost_ball};  // the approach walk loses the ball
  auto fsm = make_fsm();
  fsm.reset(0);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_FALSE(fsm.ball_estimate().has_value());
  robot.ball = geometry::Vec2(1.0, 0.0);
  robot.script = {{}, lost_ball};  // walk, then the line-up loses it
  fsm.step();
  fsm.step();
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  robot.ball = geometry::Vec2(1.0, 0.0);
  robot.script = {{}, {}, lost_ball};  // walk, line-up, then the scan loses it
  for (int i = 0; i < 3; ++i) fsm.step();
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_TRUE(decisions.asked.empty());
}

TEST_F(FsmActions, NotSeeingTheBallBeforeTheLineUpMeansSearchingAgain) {
  auto fsm = make_fsm();
  fsm.reset(0);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  EXPECT_EQ(fsm.step(), FsmState::kLineUp);
  robot.ball_visible = false;  // e.g. the referee took it away
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_TRUE(robot.line_up_balls.empty());
}

TEST_F(FsmActions, ABallFarFromWhereTheApproachLeftItIsApproachedAgain) {
  auto fsm = make_fsm();
  fsm.reset(0);
  fsm.step();
  fsm.step();
  robot.ball = geometry::Vec2(0.45, 0.15);  // the walk went elsewhere than believed
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  ASSERT_TRUE(fsm.ball_estimate().has_value());
  EXPECT_NEAR(fsm.ball_estimate()->position.x(), 0.45, 0.02);
  EXPECT_NEAR(fsm.ball_estimate()->position.y(), 0.15, 0.02);
  EXPECT_EQ(fsm.step(), FsmState::kLineUp);
}

TEST_F(FsmActions, SearchPansThenTurnsUntilTheBallIsFound) {
  robot.ball = geometry::Vec2(-1.0, 0.1);  // behind the robot: no head pan sees it
  auto fsm = make_fsm();
  fsm.reset(0);
  // One sweep per step: seven head stops out to the yaw limits, two tilts at each (the
  // second fills the gap between the two cameras' images), then half a turn; the sweep
  // after the turn finds the ball.
  std::vector<std::string> expected(14, "look");
  expected.push_back("turn");
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_EQ(robot.calls, expected);
  EXPECT_EQ(fsm.last_step().search_rung, "first sweep");
  EXPECT_EQ(fsm.last_step().sightings.size(), 28U);  // both cameras at every stop
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  ASSERT_TRUE(fsm.ball_estimate().has_value());
  EXPECT_NEAR(fsm.ball_estimate()->position.x(), 1.0, 0.03);
  EXPECT_NEAR(fsm.ball_estimate()->position.y(), -0.1, 0.03);
}

// A ball that no sweep from here shows (hidden, or in no image): the search does not turn
// in place for ever; after a sweep, a half turn and a sweep of what was behind, it walks
// somewhere else, and then somewhere else again.
TEST_F(FsmActions, ASearchThatSeesNothingMovesTheRobotElsewhere) {
  robot.ball_visible = false;
  auto fsm = make_fsm();
  fsm.reset(0);
  std::vector<std::string> moves;
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
    moves.push_back(fsm.last_step().action);
  }
  EXPECT_EQ(without_looks(robot.calls), (std::vector<std::string>{"turn", "walk", "turn", "walk",
                                                                  "turn", "walk", "turn", "walk"}));
  EXPECT_EQ(moves[1], "step left 0.60 m");
  EXPECT_EQ(moves[3], "step right 1.20 m");
  EXPECT_EQ(moves[5].rfind("walk to the field spot", 0), 0U) << moves[5];
  // The sweep after the half turn reads only the three middle pans, at two tilts.
  EXPECT_EQ(fsm.last_step().sightings.size(), 12U);
  EXPECT_EQ(fsm.last_step().search_rung, "after turning");
}

// A ball lost where it was believed (the line-up did not see it): the search starts towards
// that belief and, when it shows nothing, circles it.
TEST_F(FsmActions, ALostBallIsLookedForWhereItWasBelievedAndCircled) {
  auto fsm = make_fsm();
  fsm.reset(0);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  EXPECT_EQ(fsm.step(), FsmState::kLineUp);
  robot.ball_visible = false;
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  ASSERT_TRUE(fsm.last_step().search_hint.has_value());
  fsm.step();  // the sweep, then the half turn
  fsm.step();  // the sweep of what was behind, then a spot round the believed ball
  EXPECT_EQ(fsm.last_step().action.rfind("circle the last believed ball", 0), 0U)
      << fsm.last_step().action;
  ASSERT_FALSE(robot.walk_targets.empty());
  // The spot is 0.7 m from where the ball was believed, facing it.
  ASSERT_TRUE(fsm.last_step().search_hint.has_value());
  EXPECT_NEAR(fsm.last_step().search_hint->norm(), 0.7, 0.05);
  EXPECT_NEAR(std::atan2(fsm.last_step().search_hint->y(), fsm.last_step().search_hint->x()), 0.0,
              0.05);
}

// An approach that fouled (the spot behind the ball touches a defender) is not walked again:
// the next comes round the ball by 60 degrees, the one after by 60 the other way.
TEST_F(FsmActions, AnApproachThatFouledComesRoundTheBall) {
  auto fsm = make_fsm();
  fsm.reset(0);
  hardware::SkillResult fouled;
  fouled.foul = true;
  fouled.ball_lost = true;
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  robot.script = {fouled};
  EXPECT_EQ(fsm.step(), FsmState::kSearchBall);
  EXPECT_TRUE(fsm.last_step().foul);
  EXPECT_EQ(fsm.step(), FsmState::kApproachBall);
  robot.script = {fouled};
  fsm.step();
  fsm.step();
  fsm.step();  // the third approach
  ASSERT_EQ(robot.walk_targets.size(), 3U);
  // The robot faces the ball at the end of each approach; the spot's bearing from the
  // ball differs by the side it came round.
  const auto facing = [&](std::size_t i) { return robot.walk_targets[i].heading; };
  const auto bearing_to_spot = [&](std::size_t i) {
    const auto& t = robot.walk_targets[i];
    return std::atan2(t.y, t.x);
  };
  EXPECT_NEAR(facing(0), bearing_to_spot(0), 0.05);  // straight from where it stood
  EXPECT_GT(std::abs(facing(1) - bearing_to_spot(1)), 0.2);
  EXPECT_NE(fsm.last_step().action.find("coming round by -1.05 rad"), std::string::npos)
      << fsm.last_step().action;
}

TEST(StuckMonitorTest, NamesTheCauseOfATimeout) {
  StuckMonitor monitor;
  StepTrace step;
  step.state = "search_ball";
  step.next_state = "search_ball";
  step.end_s = 200.0;
  monitor.observe(step);
  EXPECT_EQ(monitor.timeout_cause(212.0), "stuck: no ball seen for 212 s");
  BallSighting seen;
  seen.seen = true;
  step.sightings = {seen};
  monitor.observe(step);
  step.sightings.clear();
  step.state = "line_up";
  step.next_state = "approach_ball";
  for (int i = 0; i < 7; ++i) monitor.observe(step);
  EXPECT_EQ(monitor.timeout_cause(210.0), "stuck: line-up repeated 7 times");
  step.state = "kick";
  step.next_state = "search_ball";
  step.kicked = true;
  monitor.observe(step);
  EXPECT_EQ(monitor.timeout_cause(210.0), "slow: 1 kick, the last at 200 s");
  step.kicked = false;
  step.foul = true;
  step.state = "approach_ball";
  for (int i = 0; i < 6; ++i) monitor.observe(step);
  EXPECT_EQ(monitor.timeout_cause(210.0),
            "stuck: 6 fouls since the last clean kick, the ball put back each time");
  StuckMonitor fresh;
  EXPECT_EQ(fresh.timeout_cause(10.0), "slow: no kick");
}

TEST_F(FsmActions, RunsWithTheHandCodedDecisionCore) {
  // The decision core of mode "ha" on the robot side, with no simulator linked.
  HandCodedDecisionMaker hand_coded(config);
  DribblingFsm fsm(robot.hw(), hand_coded, perception, ball, fsm_config);
  fsm.reset(0);
  for (int i = 0; i < 5; ++i) fsm.step();
  ASSERT_EQ(fsm.decisions().size(), 1U);
  EXPECT_EQ(fsm.decisions()[0].decision.source, core::DecisionSource::kHandCoded);
}

TEST_F(FsmActions, TheRefereeEndsTheTrialAndTimeInStateIsKept) {
  hardware::SkillResult goal;
  goal.trial_over = true;
  robot.script = {{}, {}, {}, goal};  // walk, line-up, scan, kick
  auto fsm = make_fsm();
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
  robot.ball_visible = false;
  fsm_config.max_steps = 10;
  auto fsm = make_fsm();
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
  c.request_nonce = 0;
  c.ball.search.pans.clear();
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.ball.search.pans = {0.0};
  c.ball.search.tilts.clear();
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.ball.search.tilts = {0.35, 0.9};  // below the Nao's lowest head pitch
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c.ball.search.tilts = {0.35};
  c.ball.approach_distance_m = -1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::behavior
