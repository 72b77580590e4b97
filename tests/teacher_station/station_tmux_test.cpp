// The ncurses station driven in tmux: real terminals of 80x24 and 160x48, real
// keystrokes, a real robot-side TeacherDecisionMaker in this process (which republishes
// its pending request), a real RobotStatus and TrialResult, and a real corrections store.
#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <future>
#include <initializer_list>
#include <iostream>
#include <sstream>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/session/session.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/teacher_link/robot_status_publisher.hpp"
#include "cdemo/teacher_link/teacher_decision_maker.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) out += buffer.data();
  pclose(pipe);
  return out;
}

// A tmux server on a socket of its own, killed with everything in it at the end.
class Tmux {
 public:
  Tmux(int width, int height)
      : socket_("cdemo_test_" + std::to_string(getpid()) + "_" + std::to_string(width)),
        width_(width),
        height_(height) {}
  ~Tmux() { (void)run("tmux -L " + socket_ + " kill-server 2>/dev/null"); }
  Tmux(const Tmux&) = delete;
  Tmux& operator=(const Tmux&) = delete;

  bool start(const std::string& command) {
    const std::string line = "tmux -L " + socket_ + " -f /dev/null new-session -d -s station -x " +
                             std::to_string(width_) + " -y " + std::to_string(height_) + " '" +
                             command + "' && echo started";
    return run(line).find("started") != std::string::npos;
  }
  void keys(const std::string& keys) {
    (void)run("tmux -L " + socket_ + " send-keys -t station " + keys);
  }
  std::string screen() { return run("tmux -L " + socket_ + " capture-pane -p -t station 2>&1"); }
  bool wait_for(const std::string& text, std::chrono::milliseconds timeout) {
    return test::wait_until([&] { return screen().find(text) != std::string::npos; }, timeout);
  }
  // The station's process has ended and its session with it.
  bool wait_ended(std::chrono::milliseconds timeout) {
    return test::wait_until(
        [&] {
          return run("tmux -L " + socket_ + " has-session -t station 2>/dev/null && echo alive")
              .empty();
        },
        timeout);
  }
  bool wait_gone(const std::string& text, std::chrono::milliseconds timeout) {
    return test::wait_until([&] { return screen().find(text) == std::string::npos; }, timeout);
  }

 private:
  std::string socket_;
  int width_;
  int height_;
};

std::vector<std::string> lines_of(const std::string& screen) {
  std::vector<std::string> out;
  std::istringstream in(screen);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The screen has exactly `height` lines, none wider than `width`.
void expect_fits(const std::string& screen, int width, int height) {
  const auto lines = lines_of(screen);
  EXPECT_EQ(static_cast<int>(lines.size()), height) << screen;
  for (const auto& line : lines) EXPECT_LE(static_cast<int>(line.size()), width) << line;
}

// The field view: the rows under its legend, right of the fan, show the robot R, its
// ball estimate o and an obstacle D that its scan sees.
void expect_field_view(const std::string& screen) {
  const auto lines = lines_of(screen);
  std::size_t legend = 0;
  std::size_t column = std::string::npos;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    column = lines[i].find("R robot o ball D obstacle");
    if (column != std::string::npos) {
      legend = i;
      break;
    }
  }
  ASSERT_NE(column, std::string::npos) << screen;
  std::string field;
  for (std::size_t i = legend + 1; i < lines.size() && i < legend + 25; ++i) {
    if (lines[i].find("proposal:") != std::string::npos) break;
    if (lines[i].size() > column) field += lines[i].substr(column) + "\n";
  }
  EXPECT_NE(field.find('R'), std::string::npos) << field;
  EXPECT_NE(field.find('o'), std::string::npos) << field;
  EXPECT_NE(field.find('D'), std::string::npos) << field;
  EXPECT_NE(field.find('G'), std::string::npos) << field;
}

// A robot in this process: its teacher link, its status and trial results on DDS.
struct Robot {
  explicit Robot(int domain)
      : participant(options(domain), "robot9"),
        client(participant, 9, config),
        live(participant, 9001, config, ""),
        status(participant),
        results(participant, dds::kTrialResultTopic, dds::kCommandWriterProfile),
        maker(participant, 9, teacher_link::TeacherMode::kDemo, config, link_config(), nullptr,
              [this](const core::Correction& c) {
                client.add_async(c.point, c.state, c.choice, c.author_robot, c.teacher);
              }) {}

  static dds::DdsOptions options(int domain) {
    dds::DdsOptions o;
    o.domain_id = domain;
    return o;
  }
  static teacher_link::TeacherLinkConfig link_config() {
    teacher_link::TeacherLinkConfig c;
    c.deadline = 60s;  // a person's time; the keystrokes end it sooner
    c.republish = 500ms;
    return c;
  }
  void publish_status() {
    teacher_link::RobotStatusInfo info;
    info.robot_id = 9;
    info.mode = "demo";
    info.fsm_state = "select_action";
    info.pose = geometry::Pose2{0.5, 0.3, 0.0};
    info.ball_seen = true;
    info.ball = geometry::Vec2(0.75, 0.3);
    ASSERT_TRUE(status.publish(info).ok());
  }
  void publish_goal() {
    msg::TrialResult r;
    r.robot_id(9);
    r.trial(0);
    r.mode("demo");
    r.scenario("case1");
    r.outcome(msg::OUTCOME_GOAL);
    r.time_s(83.0F);
    ASSERT_TRUE(results.write(r));
  }
  std::future<core::Decision> ask_direction(std::uint64_t counter) {
    behavior::DecisionContext context;
    context.point = core::DecisionPoint::kDribbleDirection;
    context.state = core::make_open_state(config, 0.4F, 2.2F);
    for (int slot : {5, 6, 7}) context.state.slot_dist[static_cast<std::size_t>(slot)] = 0.9F;
    context.state.slot_dist[0] = 0.4F;  // a close obstacle on the right edge
    context.robot_id = 9;
    context.request_id = (static_cast<std::uint64_t>(getpid()) << 32) | counter;
    return std::async(std::launch::async, [this, context] { return maker.decide(context); });
  }
  std::future<core::Decision> ask(std::uint64_t counter) {
    behavior::DecisionContext context;
    context.point = core::DecisionPoint::kAction;
    context.state = core::make_open_state(config, 0.1F, 2.0F);
    context.state.slot_dist[7] = 1.2F;  // an obstacle straight ahead, inside the field
    context.robot_id = 9;
    context.request_id = (static_cast<std::uint64_t>(getpid()) << 32) | counter;
    return std::async(std::launch::async, [this, context] { return maker.decide(context); });
  }

  core::DecisionConfig config;
  dds::Participant participant;
  store_client::StoreClient client;
  store_client::LiveCorrectionSet live;
  teacher_link::RobotStatusPublisher status;
  dds::Writer<msg::TrialResultPubSubType> results;
  teacher_link::TeacherDecisionMaker maker;
};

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
  ASSERT_TRUE(tmux.wait_for("last goal 1:23", 10s)) << tmux.screen();

  // The history: retract the older of the two corrections.
  ASSERT_TRUE(tmux.wait_for("rev 2", 10s)) << tmux.screen();
  auto ids = robot.live.snapshot();
  ASSERT_EQ(ids.size(), 2U);
  const auto older = std::min(ids[0].id, ids[1].id);
  const auto newer = std::max(ids[0].id, ids[1].id);
  tmux.keys("h");
  ASSERT_TRUE(tmux.wait_for("HISTORY:", 5s)) << tmux.screen();
  tmux.keys("k");
  tmux.keys("x");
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
  tmux.keys("Left");
  tmux.keys("Left");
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
