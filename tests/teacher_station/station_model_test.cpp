#include "cdemo/station/station_model.hpp"

#include <gtest/gtest.h>

#include "cdemo/core/free_space.hpp"
#include "cdemo/station/policy.hpp"
#include "cdemo/station/screen.hpp"
#include "cdemo/station/truth_buffer.hpp"

namespace cdemo::station {
namespace {

constexpr std::uint64_t kSecond = 1'000'000'000ULL;
constexpr std::uint64_t kNow = 1'000 * kSecond;

RequestView action_request(std::uint32_t robot, std::uint64_t id, std::uint64_t deadline_ns) {
  core::DecisionConfig config;
  RequestView r;
  r.robot_id = robot;
  r.request_id = id;
  r.point = core::DecisionPoint::kAction;
  r.state = core::make_open_state(config, 0.2F, 2.5F);
  r.proposal = core::Choice{core::Action::kShoot, -1};
  r.deadline_ns = deadline_ns;
  r.mode = "demo";
  r.tau = 0.9;
  return r;
}

RequestView direction_request(std::uint32_t robot, std::uint64_t id, std::vector<int> offered,
                              int proposal) {
  RequestView r = action_request(robot, id, kNow + 5 * kSecond);
  r.point = core::DecisionPoint::kDribbleDirection;
  r.proposal = core::Choice{core::Action::kDribble, proposal};
  r.offered_slots = std::move(offered);
  return r;
}

// The store health line names the engine, where it stores and the gateway serving,
// as much as the width allows; a lost etcd quorum shows at any width. Seen failing
// with the title as before (no engine in it).
TEST(StationModel, TheStoreLineNamesTheEngineItsEndpointsTheQuorumAndTheGateway) {
  StationModel model("alice", 15);
  StoreView store;
  store.seen = true;
  store.reachable = true;
  store.revision = 12;
  store.live_count = 40;
  store.health = "healthy";
  store.engine = "etcd";
  store.location = "10.0.0.1:2379,10.0.0.2:2379 prefix /team/";
  store.gateway = "field-2/4242";
  model.update_store(store);
  const std::string wide = render(model, 160, 24, kNow).row_text(0);
  EXPECT_NE(wide.find("store rev 12, 40 live, healthy, etcd 10.0.0.1:2379,10.0.0.2:2379 prefix "
                      "/team/ via field-2/4242"),
            std::string::npos)
      << wide;
  const std::string medium = render(model, 110, 24, kNow).row_text(0);
  EXPECT_NE(medium.find("healthy, etcd via field-2/4242"), std::string::npos) << medium;
  store.quorum = false;
  model.update_store(store);
  const std::string narrow = render(model, 80, 24, kNow).row_text(0);
  EXPECT_NE(narrow.find("etcd NO QUORUM"), std::string::npos) << narrow;
  EXPECT_LE(narrow.size(), 80U);
  store.engine = "sqlite";
  store.location = "data/corrections.db";
  store.quorum = true;
  model.update_store(store);
  const std::string sqlite = render(model, 160, 24, kNow).row_text(0);
  EXPECT_NE(sqlite.find("healthy, sqlite data/corrections.db via field-2/4242"), std::string::npos)
      << sqlite;
}

TEST(StationModel, QueueIsOldestFirstAndIgnoresRepeats) {
  StationModel model("alice", 15);
  EXPECT_TRUE(model.add_request(action_request(1, 10, kNow + kSecond), kNow));
  EXPECT_TRUE(model.add_request(action_request(2, 11, kNow + kSecond), kNow));
  EXPECT_TRUE(model.add_request(action_request(1, 10, kNow + kSecond), kNow));
  ASSERT_EQ(model.queue().size(), 2U);
  EXPECT_EQ(model.queue()[0].robot_id, 1U);
  EXPECT_EQ(model.selected()->request_id, 10U);
}

TEST(StationModel, RefusesRequestsPastTheirDeadlineAndExpiresOthers) {
  StationModel model("alice", 15);
  EXPECT_FALSE(model.add_request(action_request(1, 1, kNow - 1), kNow));
  EXPECT_TRUE(model.add_request(action_request(1, 2, kNow + kSecond), kNow));
  EXPECT_TRUE(model.add_request(action_request(2, 3, kNow + 3 * kSecond), kNow));
  (void)model.handle_key(Key::kNextRequest, kNow);
  EXPECT_EQ(model.selected()->request_id, 3U);
  EXPECT_EQ(model.expire(kNow + 2 * kSecond), 1U);
  ASSERT_EQ(model.queue().size(), 1U);
  // The teacher stays on the request they were looking at.
  EXPECT_EQ(model.selected()->request_id, 3U);
  EXPECT_TRUE(model.log_lines().back().warning);
}

TEST(StationModel, ApproveAnswersTheSelectedRequestAndRemovesIt) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(4, 7, kNow + kSecond), kNow));
  auto command = model.handle_key(Key::kApprove, kNow);
  ASSERT_TRUE(command.has_value());
  const auto* answer = std::get_if<Answer>(&*command);
  ASSERT_NE(answer, nullptr);
  EXPECT_EQ(answer->robot_id, 4U);
  EXPECT_EQ(answer->request_id, 7U);
  EXPECT_FALSE(answer->revise);
  EXPECT_TRUE(model.queue().empty());
  EXPECT_EQ(model.answers_sent(), 1U);
}

TEST(StationModel, ReviseActionGivesTheOtherAction) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  auto command = model.handle_key(Key::kReviseDribble, kNow);
  ASSERT_TRUE(command.has_value());
  const auto& answer = std::get<Answer>(*command);
  EXPECT_TRUE(answer.revise);
  EXPECT_EQ(answer.revised.action, core::Action::kDribble);
  EXPECT_EQ(answer.revised.slot, -1);
}

TEST(StationModel, SlotKeysDoNothingAtTheActionPoint) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  EXPECT_FALSE(model.handle_key(Key::kSlotLeft, kNow).has_value());
  EXPECT_FALSE(model.handle_key(Key::kReviseSlot, kNow).has_value());
  EXPECT_EQ(model.queue().size(), 1U);
}

TEST(StationModel, CursorStartsOnTheProposalAndSkipsSlotsNotOffered) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(direction_request(1, 1, {2, 5, 6, 11}, 5), kNow));
  EXPECT_EQ(model.slot_cursor(), 5);
  (void)model.handle_key(Key::kSlotLeft, kNow);  // towards higher slots
  EXPECT_EQ(model.slot_cursor(), 6);
  (void)model.handle_key(Key::kSlotLeft, kNow);
  EXPECT_EQ(model.slot_cursor(), 11);
  (void)model.handle_key(Key::kSlotLeft, kNow);  // no further offered slot
  EXPECT_EQ(model.slot_cursor(), 11);
  for (int i = 0; i < 5; ++i) (void)model.handle_key(Key::kSlotRight, kNow);
  EXPECT_EQ(model.slot_cursor(), 2);
  // s/d do not apply to a direction request.
  EXPECT_FALSE(model.handle_key(Key::kReviseShoot, kNow).has_value());
  auto command = model.handle_key(Key::kReviseSlot, kNow);
  ASSERT_TRUE(command.has_value());
  const auto& answer = std::get<Answer>(*command);
  EXPECT_TRUE(answer.revise);
  EXPECT_EQ(answer.revised.slot, 2);
}

TEST(StationModel, UndoTargetsTheNewestLiveCorrectionOnce) {
  StationModel model("alice", 15);
  EXPECT_FALSE(model.handle_key(Key::kUndo, kNow).has_value());
  model.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  model.update_correction(
      CorrectionView{6, 12, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  auto first = model.handle_key(Key::kUndo, kNow);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(std::get<UndoCommand>(*first).correction_id, 6U);
  // While the first undo is in flight a second one goes to the next correction.
  auto second = model.handle_key(Key::kUndo, kNow);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(std::get<UndoCommand>(*second).correction_id, 5U);
  model.undo_finished(5, false, "timeout", kNow);
  model.update_correction(
      CorrectionView{6, 13, core::DecisionPoint::kAction, {}, 1, false, "alice", {}});
  ASSERT_TRUE(model.undo_target().has_value());
  EXPECT_EQ(model.undo_target()->id, 5U);
}

TEST(StationModel, RobotsGoLostAndComeBack) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 3;
  robot.mode = "demo";
  model.update_robot(robot);
  model.set_robot_alive(3, false);
  EXPECT_FALSE(model.robots().at(3).alive);
  model.set_robot_alive(3, true);
  EXPECT_TRUE(model.robots().at(3).alive);
}

TEST(StationModel, RejectsBadConstructorArguments) {
  EXPECT_THROW(StationModel("", 15), std::invalid_argument);
  EXPECT_THROW(StationModel("a", 0), std::invalid_argument);
}

TEST(Policies, ReviseAllFlipsTheActionAndPicksAnotherOfferedSlot) {
  auto request = action_request(1, 1, kNow + kSecond);
  auto answer = revise_answer(request);
  EXPECT_TRUE(answer.revise);
  EXPECT_EQ(answer.revised.action, core::Action::kDribble);
  auto direction = direction_request(1, 2, {3, 7, 9}, 7);
  auto slot = revise_answer(direction);
  EXPECT_TRUE(slot.revise);
  EXPECT_EQ(slot.revised.slot, 3);  // farthest from 7
  EXPECT_NE(slot.revised.slot, 7);
}

TEST(Policies, AlternateRevisesEverySecondRequest) {
  AlternatePolicy policy(2);
  auto request = action_request(1, 1, kNow + kSecond);
  EXPECT_FALSE(policy.answer(request, nullptr)->revise);
  EXPECT_TRUE(policy.answer(request, nullptr)->revise);
  EXPECT_FALSE(policy.answer(request, nullptr)->revise);
  EXPECT_THROW(AlternatePolicy(0), std::invalid_argument);
}

TEST(Policies, FactoryKnowsTheSimplePolicies) {
  for (const auto& name : simple_policy_names()) {
    auto policy = make_simple_policy(name);
    ASSERT_NE(policy, nullptr) << name;
    EXPECT_EQ(policy->name(), name);
  }
  EXPECT_EQ(make_simple_policy("nonsense"), nullptr);
  SilentPolicy silent;
  EXPECT_FALSE(silent.answer(action_request(1, 1, kNow), nullptr).has_value());
}

TEST(Screen, FitsEightyByTwentyFourWithEveryPane) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 1;
  robot.mode = "demo";
  robot.fsm_state = "select_direction";
  model.update_robot(robot);
  auto request = direction_request(1, 42, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14}, 7);
  request.state.slot_dist[3] = 1.0F;
  request.state.goal_flags[7] = 1;
  request.state.goal_flags[8] = 1;
  request.match = core::Match{9, 0.87, core::Choice{core::Action::kDribble, 4}, 7};
  ASSERT_TRUE(model.add_request(request, kNow));
  const Canvas canvas = render(model, 80, 24, kNow);
  ASSERT_EQ(canvas.width(), 80);
  ASSERT_EQ(canvas.height(), 24);
  const std::string screen = canvas.to_string();
  EXPECT_NE(screen.find("Robots (1)"), std::string::npos) << screen;
  EXPECT_NE(screen.find("Queue (1"), std::string::npos) << screen;
  EXPECT_NE(screen.find("R1 #42"), std::string::npos) << screen;
  EXPECT_NE(screen.find("proposal: slot 7"), std::string::npos) << screen;
  EXPECT_NE(screen.find("similarity 0.87 <= tau"), std::string::npos) << screen;
  EXPECT_NE(screen.find('G'), std::string::npos) << screen;  // goal slots on the fan
  EXPECT_NE(screen.find('#'), std::string::npos) << screen;  // the obstacle in slot 3
  EXPECT_NE(canvas.row_text(23).find("a approve"), std::string::npos);
  EXPECT_NE(canvas.row_text(23).find("q quit"), std::string::npos);
  EXPECT_NE(canvas.row_text(23).find("? help"), std::string::npos);
  EXPECT_NE(screen.find("store: not seen"), std::string::npos) << screen;
}

TEST(Screen, FanPutsSlotZeroOnTheRight) {
  auto request = direction_request(1, 1, {0, 14}, 0);
  Canvas canvas(44, 9);
  draw_fan(canvas, 0, 0, 44, 9, request, 14, 4.0);
  // Labels: '0' right of the robot, 'e' (slot 14) left of it.
  int zero_col = -1;
  int last_col = -1;
  for (int row = 0; row < 9; ++row) {
    for (int col = 0; col < 44; ++col) {
      if (canvas.at(row, col) == '0') zero_col = col;
      if (canvas.at(row, col) == 'e') last_col = col;
    }
  }
  ASSERT_GE(zero_col, 0) << canvas.to_string();
  ASSERT_GE(last_col, 0) << canvas.to_string();
  EXPECT_GT(zero_col, 22);
  EXPECT_LT(last_col, 22);
}

TEST(StationModel, QuitAsksFirstWhileRequestsArePending) {
  StationModel model("alice", 15);
  EXPECT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  EXPECT_FALSE(model.handle_key(Key::kQuit, kNow).has_value());
  EXPECT_TRUE(model.quit_asked());
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("Quit anyway?"), std::string::npos);
  EXPECT_FALSE(model.handle_key(Key::kApprove, kNow).has_value());  // any other key: stay
  EXPECT_FALSE(model.quit_asked());
  EXPECT_EQ(model.queue().size(), 1U);
  (void)model.handle_key(Key::kQuit, kNow);
  auto quit = model.handle_key(Key::kYes, kNow);
  ASSERT_TRUE(quit.has_value());
  EXPECT_TRUE(std::holds_alternative<QuitCommand>(*quit));
  StationModel idle("bob", 15);
  auto at_once = idle.handle_key(Key::kQuit, kNow);
  ASSERT_TRUE(at_once.has_value());
  EXPECT_TRUE(std::holds_alternative<QuitCommand>(*at_once));
}

TEST(StationModel, ARepublishedRequestAnsweredHereOrElsewhereDoesNotComeBack) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  ASSERT_TRUE(model.handle_key(Key::kApprove, kNow).has_value());
  EXPECT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  EXPECT_TRUE(model.queue().empty());
  ASSERT_TRUE(model.add_request(action_request(2, 5, kNow + kSecond), kNow));
  model.answer_seen(FeedbackView{2, 5, false, {}, "bob"}, kNow);
  EXPECT_TRUE(model.queue().empty());
  EXPECT_EQ(model.stats().answered_elsewhere, 1U);
  EXPECT_NE(model.log_lines().back().text.find("R2 #5: approved at another station (bob)"),
            std::string::npos);
  EXPECT_TRUE(model.add_request(action_request(2, 5, kNow + kSecond), kNow));
  EXPECT_TRUE(model.queue().empty());
}

TEST(StationModel, AGoneOrFinishedRobotsRequestsLeaveTheQueue) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 1;
  model.update_robot(robot);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  model.set_robot_alive(1, false);
  EXPECT_TRUE(model.queue().empty());
  EXPECT_EQ(model.stats().dropped, 1U);
  robot.fsm_state = "trials_done";
  model.update_robot(robot);
  model.set_robot_alive(1, false);
  EXPECT_FALSE(model.add_request(action_request(1, 2, kNow + kSecond), kNow));
  const std::string screen = render(model, 80, 24, kNow).to_string();
  EXPECT_NE(screen.find("FINISHED"), std::string::npos) << screen;
  EXPECT_EQ(screen.find("LOST"), std::string::npos) << screen;
}

TEST(StationModel, AnAnswerTheRobotDidNotGetIsSentAgainAndALostRobotsRequestComesBack) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + 10 * kSecond), kNow));
  ASSERT_TRUE(model.handle_key(Key::kApprove, kNow).has_value());
  (void)model.add_request(action_request(1, 1, kNow + 10 * kSecond), kNow + kSecond / 2);
  EXPECT_TRUE(model.take_resends().empty()) << "a copy in flight when we answered";
  (void)model.add_request(action_request(1, 1, kNow + 10 * kSecond), kNow + 2 * kSecond);
  const auto again = model.take_resends();
  ASSERT_EQ(again.size(), 1U);
  EXPECT_EQ(again[0].request_id, 1U);
  EXPECT_TRUE(model.queue().empty());
  RobotView robot;
  robot.robot_id = 2;
  model.update_robot(robot);
  ASSERT_TRUE(model.add_request(action_request(2, 7, kNow + 10 * kSecond), kNow));
  model.set_robot_alive(2, false);
  EXPECT_TRUE(model.queue().empty());
  model.set_robot_alive(2, true);
  ASSERT_TRUE(model.add_request(action_request(2, 7, kNow + 10 * kSecond), kNow + kSecond));
  EXPECT_EQ(model.queue().size(), 1U) << "the republished request of a robot back again";
}

TEST(StationModel, ReviseToTheProposalApprovesAndStoresNothing) {
  StationModel model("alice", 15);
  auto request = action_request(1, 1, kNow + kSecond);
  request.proposal.action = core::Action::kDribble;
  ASSERT_TRUE(model.add_request(request, kNow));
  auto command = model.handle_key(Key::kReviseDribble, kNow);
  ASSERT_TRUE(command.has_value());
  EXPECT_FALSE(std::get<Answer>(*command).revise);
  EXPECT_EQ(model.stats().approved, 1U);
}

TEST(StationModel, HistoryRetractsAnOlderCorrectionAndRedoesIt) {
  StationModel model("alice", 15);
  model.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  model.update_correction(
      CorrectionView{6, 12, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  model.update_correction(
      CorrectionView{7, 13, core::DecisionPoint::kAction, {}, 1, true, "bob", {}});
  ASSERT_EQ(model.history().size(), 2U);                            // bob's is not this teacher's
  EXPECT_FALSE(model.handle_key(Key::kRetract, kNow).has_value());  // history not open
  (void)model.handle_key(Key::kHistory, kNow);
  EXPECT_EQ(model.focus(), Focus::kHistory);
  (void)model.handle_key(Key::kPrevRequest, kNow);
  auto retract = model.handle_key(Key::kRetract, kNow);
  ASSERT_TRUE(retract.has_value());
  EXPECT_EQ(std::get<UndoCommand>(*retract).correction_id, 5U);
  model.update_correction(
      CorrectionView{5, 14, core::DecisionPoint::kAction, {}, 1, false, "alice", {}});
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("retracted"), std::string::npos);
  auto redo = model.handle_key(Key::kRedo, kNow);
  ASSERT_TRUE(redo.has_value());
  EXPECT_EQ(std::get<RedoCommand>(*redo).correction.id, 5U);
  (void)model.handle_key(Key::kNextRequest, kNow);
  EXPECT_FALSE(model.handle_key(Key::kRedo, kNow).has_value());  // 6 is live
}

// The stream, a catch-up and the station's own acknowledgements can deliver a newer
// correction first; the list is in id order anyway, and an arrival while the history is
// open leaves the cursor on the entry it was on (the tmux test once retracted the newer
// correction after "up" because the list was in arrival order).
TEST(StationModel, HistoryIsInIdOrderWhateverTheArrivalOrder) {
  StationModel model("alice", 15);
  model.update_correction(
      CorrectionView{6, 12, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  model.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  ASSERT_EQ(model.history().size(), 2U);
  EXPECT_EQ(model.history()[0].correction.id, 5U);
  EXPECT_EQ(model.history()[1].correction.id, 6U);
  (void)model.handle_key(Key::kHistory, kNow);
  (void)model.handle_key(Key::kPrevRequest, kNow);  // from the newest up to the older
  EXPECT_EQ(model.history()[model.history_cursor()].correction.id, 5U);
  model.update_correction(
      CorrectionView{4, 9, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  ASSERT_EQ(model.history().size(), 3U);
  EXPECT_EQ(model.history()[model.history_cursor()].correction.id, 5U);
  auto retract = model.handle_key(Key::kRetract, kNow);
  ASSERT_TRUE(retract.has_value());
  EXPECT_EQ(std::get<UndoCommand>(*retract).correction_id, 5U);
}

TEST(StationModel, NoKeyActsWhileTheScreenIsIncompleteOrTheHelpIsOpen) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  model.set_screen_complete(false);
  EXPECT_FALSE(model.handle_key(Key::kApprove, kNow).has_value());
  EXPECT_EQ(model.queue().size(), 1U);
  model.set_screen_complete(true);
  (void)model.handle_key(Key::kHelp, kNow);
  EXPECT_TRUE(model.help_open());
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("Keys (any key closes this)"),
            std::string::npos);
  EXPECT_FALSE(model.handle_key(Key::kApprove, kNow).has_value());
  EXPECT_FALSE(model.help_open());
  EXPECT_EQ(model.queue().size(), 1U);
}

TEST(StationModel, EveryLogLineReachesTheSinkWithShortRequestNumbers) {
  StationModel model("alice", 15);
  std::vector<std::string> sunk;
  model.set_log_sink([&](const LogLine& line) { sunk.push_back(line.text); });
  ASSERT_TRUE(model.add_request(action_request(11, (7ULL << 32) | 3, kNow + kSecond), kNow));
  ASSERT_TRUE(model.handle_key(Key::kApprove, kNow).has_value());
  ASSERT_FALSE(sunk.empty());
  EXPECT_NE(sunk.back().find("R11 #3 action: approve"), std::string::npos) << sunk.back();
}

TEST(Screen, ALargeTerminalShowsTheHistoryBesideTheRequestAndEverySlot) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 1;
  robot.pose_x = 0.5F;
  robot.ball_seen = true;
  robot.ball_x = 1.0F;
  model.update_robot(robot);
  auto request = direction_request(1, 42, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14}, 14);
  request.state.slot_dist[0] = 0.3F;
  request.state.slot_dist[7] = 1.0F;
  ASSERT_TRUE(model.add_request(request, kNow));
  model.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  const std::string screen = render(model, 160, 48, kNow).to_string();
  EXPECT_NE(screen.find("History (1)"), std::string::npos) << screen;
  EXPECT_NE(screen.find(" 14 "), std::string::npos) << screen;
  EXPECT_NE(screen.find('P'), std::string::npos) << screen;
  EXPECT_NE(screen.find('o'), std::string::npos) << screen;
  EXPECT_NE(screen.find('D'), std::string::npos) << screen;
  EXPECT_NE(screen.find('R'), std::string::npos) << screen;
}

// Issue 27: keys that came together are held; y alone does them in order, any other key
// drops them; an unmapped key closes the quit question; below 80x24 q does nothing.
TEST(StationModel, KeysThatCameTogetherAreHeldUntilALoneKeyDecides) {
  StationModel model("alice", 15);
  model.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  model.update_correction(
      CorrectionView{6, 12, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  const std::vector<KeyPress> uuqy{
      {Key::kUndo, "u"}, {Key::kUndo, "u"}, {Key::kQuit, "q"}, {Key::kYes, "y"}};
  EXPECT_TRUE(model.handle_input(uuqy, true, kNow).empty());
  EXPECT_EQ(model.held_keys().size(), 4U);
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("4 keys came at once"), std::string::npos);
  EXPECT_TRUE(model.handle_input({{Key::kYes, "y"}}, true, kNow).empty());  // together: held too
  EXPECT_EQ(model.held_keys().size(), 5U);
  const auto done = model.handle_input({{Key::kYes, "y"}}, false, kNow);
  ASSERT_EQ(done.size(), 3U);  // undo, undo, quit; the y after the quit is not done
  EXPECT_EQ(std::get<UndoCommand>(done[0]).correction_id, 6U);
  EXPECT_EQ(std::get<UndoCommand>(done[1]).correction_id, 5U);
  EXPECT_TRUE(std::holds_alternative<QuitCommand>(done[2]));
  EXPECT_EQ(model.store_operations().size(), 2U);
  EXPECT_TRUE(model.held_keys().empty());

  StationModel other("alice", 15);
  other.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, {}, 1, true, "alice", {}});
  (void)other.handle_input({{Key::kUndo, "u"}}, true, kNow);
  EXPECT_TRUE(other.handle_input({{Key::kOther, "n"}}, false, kNow).empty());
  EXPECT_TRUE(other.held_keys().empty());
  EXPECT_TRUE(other.store_operations().empty());
}

TEST(StationModel, AnUnmappedKeyClosesTheQuitQuestionAndNoKeyActsBelowEightyByTwentyFour) {
  StationModel model("alice", 15);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  (void)model.handle_key(Key::kQuit, kNow);
  ASSERT_TRUE(model.quit_asked());
  EXPECT_FALSE(model.handle_key(Key::kOther, kNow).has_value());
  EXPECT_FALSE(model.quit_asked());
  model.set_screen_complete(false);
  EXPECT_FALSE(model.handle_key(Key::kQuit, kNow).has_value());
  EXPECT_FALSE(model.quit_asked());
  EXPECT_TRUE(model.handle_input({{Key::kApprove, "a"}}, false, kNow).empty());
  EXPECT_EQ(model.queue().size(), 1U);
}

// A redone entry says "redone as #N" and r there does nothing; a restarted station
// knows it from the copy's state and choice.
TEST(StationModel, ARedoneEntrySaysSoAndIsNotRedoneAgain) {
  StationModel model("alice", 15);
  core::DecisionConfig config;
  const auto state = core::make_open_state(config, 0.2F, 2.5F);
  const core::Choice dribble{core::Action::kDribble, -1};
  model.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, dribble, 1, false, "alice", state});
  (void)model.handle_key(Key::kHistory, kNow);
  auto redo = model.handle_key(Key::kRedo, kNow);
  ASSERT_TRUE(redo.has_value());
  model.redo_finished(5, true, 8, "at revision 12", kNow);
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("redone as #8"), std::string::npos);
  EXPECT_FALSE(model.handle_key(Key::kRedo, kNow).has_value());

  StationModel restarted("alice", 15);
  restarted.update_correction(
      CorrectionView{5, 10, core::DecisionPoint::kAction, dribble, 1, false, "alice", state});
  restarted.update_correction(
      CorrectionView{8, 12, core::DecisionPoint::kAction, dribble, 1, true, "alice", state});
  EXPECT_EQ(restarted.history()[0].redone_as, 8U);
}

TEST(Screen, TheLogWrapsLongLinesAndScrollsBack) {
  StationModel model("alice", 15);
  for (int i = 0; i < 6; ++i) model.log("line " + std::to_string(i), kNow);
  model.log(std::string(70, 'x') + " the end of a long warning", kNow, true);
  std::string screen = render(model, 80, 24, kNow).to_string();
  EXPECT_NE(screen.find(" warning"), std::string::npos) << screen;  // wrapped, not cut
  EXPECT_NE(screen.find("xxxxxxxxxx"), std::string::npos) << screen;
  (void)model.handle_key(Key::kLogOlder, kNow);
  screen = render(model, 80, 24, kNow).to_string();
  EXPECT_NE(screen.find("line 4"), std::string::npos) << screen;
  EXPECT_NE(screen.find("PgDn newer"), std::string::npos) << screen;
  (void)model.handle_key(Key::kLogNewer, kNow);
  EXPECT_EQ(model.log_scroll(), 0U);
}

// Issue 27: what came of an answer (a foul in the same trial, the trial's end, the next
// request), a state answered before, and the robot's own tallies.
TEST(StationModel, AnAnswersResultComesFromWhatTheRobotDoesNext) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 1;
  robot.mode = "demo";
  model.update_robot(robot);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  ASSERT_TRUE(model.handle_key(Key::kReviseDribble, kNow).has_value());
  ASSERT_NE(model.last_answer(1), nullptr);
  EXPECT_TRUE(model.last_answer(1)->result.empty());
  ASSERT_TRUE(model.add_request(action_request(1, 2, kNow + kSecond), kNow));
  EXPECT_EQ(model.last_answer(1)->short_result, "then #2");
  robot.trial_fouls = 1;  // reported after the next request: the foul still wins
  model.update_robot(robot);
  EXPECT_EQ(model.last_answer(1)->short_result, "foul");
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("#1 dribble: foul"), std::string::npos);
  ASSERT_TRUE(model.handle_key(Key::kApprove, kNow).has_value());  // #2, shoot
  model.add_trial(TrialView{1, 0, "goal", 83.0, 1, "case1"}, kNow);
  EXPECT_EQ(model.last_answer(1)->result, "trial 1 ended: goal in 1:23");
}

// Issue 25: in ask mode the robot decides alone between its questions; what follows a
// decision taken alone (here the trial's end) is not credited to the teacher's answer.
TEST(StationModel, AnAnswerIsNotCreditedWithWhatFollowsADecisionTakenAlone) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 1;
  robot.mode = "ask";
  robot.last_decision = "shoot";
  robot.last_decider = "hand-coded";  // a decision before the request
  model.update_robot(robot);
  ASSERT_TRUE(model.add_request(action_request(1, 1, kNow + kSecond), kNow));
  ASSERT_TRUE(model.handle_key(Key::kReviseDribble, kNow).has_value());
  model.update_robot(robot);  // a status from before the answer: nothing follows from it
  EXPECT_TRUE(model.last_answer(1)->result.empty());
  robot.last_decision = "dribble";
  robot.last_decider = "teacher";  // the answer, applied
  model.update_robot(robot);
  EXPECT_TRUE(model.last_answer(1)->result.empty());
  robot.last_decision = "slot 3";
  robot.last_decider = "correction";  // then a decision alone
  model.update_robot(robot);
  EXPECT_EQ(model.last_answer(1)->short_result, "alone");
  EXPECT_EQ(model.last_answer(1)->result, "then decided alone: slot 3 (correction)");
  robot.trial_fouls = 1;
  model.update_robot(robot);
  model.add_trial(TrialView{1, 0, "out", 83.0, 1, "case1"}, kNow);
  EXPECT_EQ(model.last_answer(1)->short_result, "alone") << "credited with the robot's doing";
}

TEST(StationModel, ARequestInAStateThisTeacherAnsweredIsFlagged) {
  StationModel model("alice", 15);
  const auto request = action_request(1, 1, kNow + kSecond);
  model.update_correction(CorrectionView{4,
                                         10,
                                         core::DecisionPoint::kAction,
                                         {core::Action::kDribble, -1},
                                         1,
                                         true,
                                         "alice",
                                         request.state});
  model.update_correction(CorrectionView{5,
                                         11,
                                         core::DecisionPoint::kAction,
                                         {core::Action::kShoot, -1},
                                         1,
                                         true,
                                         "bob",
                                         request.state});
  ASSERT_TRUE(model.add_request(request, kNow));
  const auto repeat = model.answered_before(request);
  ASSERT_TRUE(repeat.has_value());
  EXPECT_EQ(repeat->correction_id, 4U);  // this teacher's, not bob's
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("you answered dribble here before (#4"),
            std::string::npos);
  auto elsewhere = action_request(1, 2, kNow + kSecond);
  core::DecisionConfig config;
  elsewhere.state = core::make_open_state(config, 1.2F, 1.0F);
  for (auto& d : elsewhere.state.slot_dist) d = 0.5F;
  EXPECT_FALSE(model.answered_before(elsewhere).has_value());
}

TEST(Screen, TheRobotsTalliesWinWhenItCountedMoreTrials) {
  StationModel model("alice", 15);
  RobotView robot;
  robot.robot_id = 2;
  robot.trials_ended = 3;
  robot.goals = 2;
  robot.last_outcome = "goal";
  robot.last_time_s = 83.0;
  model.update_robot(robot);
  model.add_trial(TrialView{2, 2, "goal", 83.0, 0, "case1"}, kNow);  // the one seen here
  EXPECT_NE(render(model, 80, 24, kNow).to_string().find("goals 2/3, last goal 1:23"),
            std::string::npos);
}

TEST(Screen, TheWholeHelpFitsEightyByTwentyFour) {
  StationModel model("alice", 15);
  (void)model.handle_key(Key::kHelp, kNow);
  const std::string screen = render(model, 80, 24, kNow).to_string();
  for (const auto& line : help_lines()) {
    EXPECT_NE(screen.find(line), std::string::npos) << line << "\n" << screen;
  }
}

TEST(Screen, SaysSoWhenTheTerminalIsTooSmall) {
  StationModel model("alice", 15);
  const Canvas canvas = render(model, 60, 20, kNow);
  EXPECT_NE(canvas.to_string().find("terminal too small"), std::string::npos);
}

}  // namespace
}  // namespace cdemo::station

namespace cdemo::station {
namespace {

TruthView truth_for(std::uint32_t robot, std::uint64_t request) {
  TruthView t;
  t.robot_id = robot;
  t.request_id = request;
  return t;
}

// Issue 14: an ask-mode robot 2 publishes a truth before every decision, also the
// ones it does not ask about; robot 1's truth, with the smaller key, must still be
// there when robot 1's request comes.
TEST(TruthBuffer, AChattyRobotDoesNotPushOutAnotherRobotsTruth) {
  TruthBuffer buffer(16);
  buffer.add(truth_for(1, 5));
  for (std::uint64_t i = 1; i <= 1000; ++i) buffer.add(truth_for(2, i));
  buffer.add(truth_for(1, 6));
  for (std::uint64_t i = 1001; i <= 2000; ++i) buffer.add(truth_for(2, i));
  ASSERT_TRUE(buffer.take(1, 6).has_value());
  ASSERT_TRUE(buffer.take(1, 5).has_value());
  EXPECT_FALSE(buffer.take(1, 5).has_value()) << "taken once";
  // Each robot keeps its newest truths only, dropped oldest first.
  EXPECT_EQ(buffer.size(2), 16U);
  EXPECT_FALSE(buffer.take(2, 1984).has_value());
  EXPECT_TRUE(buffer.take(2, 2000).has_value());
  EXPECT_TRUE(buffer.take(2, 1985).has_value());
  EXPECT_EQ(buffer.size(), 14U);
}

TEST(TruthBuffer, ASecondTruthForOneRequestReplacesTheFirst) {
  TruthBuffer buffer(4);
  auto t = truth_for(3, 9);
  t.ball_x = 1.0;
  buffer.add(t);
  t.ball_x = 2.0;
  buffer.add(t);
  EXPECT_EQ(buffer.size(3), 1U);
  EXPECT_DOUBLE_EQ(buffer.take(3, 9)->ball_x, 2.0);
  EXPECT_THROW(TruthBuffer(0), std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::station
