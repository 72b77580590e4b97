// The StationInTmux harness: a tmux server of its own, the screen's lines, and a robot
// in the test process (its teacher link, status and trial results on DDS, a store
// client and a live correction set). Shared by the station's tmux tests.
#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <future>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/teacher_link/robot_status_publisher.hpp"
#include "cdemo/teacher_link/teacher_decision_maker.hpp"
#include "support/test_support.hpp"

namespace cdemo::tmux_test {

using namespace std::chrono_literals;

inline std::string run(const std::string& command) {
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
  // One key as a person presses it: never in the same read as the next one (keys that
  // come together are held by the station, issue 27).
  void press(const std::string& key) {
    keys(key);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  // Bytes written to the station's terminal in one go, as hex ("75 75 71 79": uuqy):
  // what a paste or keys typed ahead over a slow link look like to the station.
  void bytes(const std::string& hex) {
    (void)run("tmux -L " + socket_ + " send-keys -t station -H " + hex);
  }
  // A paste of `text` (no single quotes), bracketed if the station asked for it.
  void paste(const std::string& text) {
    (void)run("tmux -L " + socket_ + " set-buffer -b cdemo '" + text + "' && tmux -L " + socket_ +
              " paste-buffer -p -b cdemo -t station");
  }
  void resize(int width, int height) {
    (void)run("tmux -L " + socket_ + " resize-window -t station -x " + std::to_string(width) +
              " -y " + std::to_string(height));
  }
  [[nodiscard]] bool alive() {
    return !run("tmux -L " + socket_ + " has-session -t station 2>/dev/null && echo alive").empty();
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

inline std::vector<std::string> lines_of(const std::string& screen) {
  std::vector<std::string> out;
  std::istringstream in(screen);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The screen has exactly `height` lines, none wider than `width`.
inline void expect_fits(const std::string& screen, int width, int height) {
  const auto lines = lines_of(screen);
  EXPECT_EQ(static_cast<int>(lines.size()), height) << screen;
  for (const auto& line : lines) EXPECT_LE(static_cast<int>(line.size()), width) << line;
}

// The field view: the rows under its legend, right of the fan, show the robot R, its
// ball estimate o and an obstacle D that its scan sees.
inline void expect_field_view(const std::string& screen) {
  const auto lines = lines_of(screen);
  std::size_t legend = 0;
  std::size_t column = std::string::npos;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    column = lines[i].find("R robot");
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
                client.add_async(c.point, c.state, c.choice, c.author_robot, c.teacher, c.kind);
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
  static teacher_link::RobotStatusInfo status_info(double heading = 0.0) {
    teacher_link::RobotStatusInfo info;
    info.robot_id = 9;
    info.mode = "demo";
    info.fsm_state = "select_action";
    info.pose = geometry::Pose2{0.5, 0.3, heading};
    info.ball_seen = true;
    info.ball = geometry::Vec2(0.75, 0.3);
    return info;
  }
  void publish_status(double heading = 0.0) {
    ASSERT_TRUE(status.publish(status_info(heading)).ok());
  }
  void publish_status(const teacher_link::RobotStatusInfo& info) {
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
  // A request at `point` in `state`; the decision maker works out its proposal and reason.
  std::future<core::Decision> ask_in(std::uint64_t counter, core::DecisionPoint point,
                                     const core::ObservedState& state) {
    behavior::DecisionContext context;
    context.point = point;
    context.state = state;
    context.robot_id = 9;
    context.request_id = (static_cast<std::uint64_t>(getpid()) << 32) | counter;
    return std::async(std::launch::async, [this, context] { return maker.decide(context); });
  }
  std::future<core::Decision> ask_direction(std::uint64_t counter) {
    auto state = core::make_open_state(config, 0.4F, 2.2F);
    for (int slot : {5, 6, 7}) state.slot_dist[static_cast<std::size_t>(slot)] = 0.9F;
    state.slot_dist[0] = 0.4F;  // a close obstacle on the right edge
    return ask_in(counter, core::DecisionPoint::kDribbleDirection, state);
  }
  std::future<core::Decision> ask(std::uint64_t counter) {
    auto state = core::make_open_state(config, 0.1F, 2.0F);
    state.slot_dist[7] = 1.2F;  // an obstacle straight ahead, inside the field
    return ask_in(counter, core::DecisionPoint::kAction, state);
  }

  core::DecisionConfig config;
  dds::Participant participant;
  store_client::StoreClient client;
  store_client::LiveCorrectionSet live;
  teacher_link::RobotStatusPublisher status;
  dds::Writer<msg::TrialResultPubSubType> results;
  teacher_link::TeacherDecisionMaker maker;
};

// A store, a station of teacher alice in tmux and robot 9, all on a domain of their own.
class Session {
 public:
  Session(int width, int height)
      : domain_id_(test::unique_domain_id()),
        store_(test::binary("corrections_store/corrections_store"),
               {"--db", dir_.file("store.db"), "--domain", std::to_string(domain_id_)},
               dir_.file("store")),
        tmux(width, height) {}

  std::string station_command() const {
    return test::binary("teacher_station/teacher_station") + " --domain " +
           std::to_string(domain_id_) + " --teacher-id alice --log-file " + log_path();
  }
  std::string log_path() const { return dir_.file("station.log"); }
  std::string logged() const {
    std::ifstream log(log_path());
    return std::string((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  }

  // Station up, robot matched with it and with the store, its status shown.
  void start(double heading = 0.0) {
    ASSERT_TRUE(tmux.start(station_command()));
    ASSERT_TRUE(tmux.wait_for("cdemo teacher | alice", 10s)) << tmux.screen();
    robot = std::make_unique<Robot>(domain_id_);
    ASSERT_TRUE(test::wait_until([&] { return robot->maker.teachers_matched() > 0; }, 10s));
    ASSERT_TRUE(robot->client.wait_for_store(10s));
    robot->publish_status(heading);
    ASSERT_TRUE(tmux.wait_for("select_action", 10s)) << tmux.screen();
    std::this_thread::sleep_for(300ms);  // the station's feedback writer matches the robot
  }

  // The robot asks; the teacher revises shoot to dribble; the correction is stored and
  // the station has it in its history.
  void revise(std::uint64_t counter) {
    const std::size_t before = robot->live.size();
    auto pending = robot->ask(counter);
    ASSERT_TRUE(tmux.wait_for("R9 #" + std::to_string(counter), 10s)) << tmux.screen();
    ASSERT_TRUE(tmux.wait_for("proposal: shoot", 5s)) << tmux.screen();
    tmux.keys("d");
    ASSERT_EQ(pending.wait_for(10s), std::future_status::ready) << tmux.screen();
    ASSERT_EQ(pending.get().final_choice.action, core::Action::kDribble);
    ASSERT_TRUE(robot->client.wait_idle(10s));
    ASSERT_TRUE(test::wait_until([&] { return robot->live.size() == before + 1; }, 10s));
    ASSERT_TRUE(tmux.wait_for("stored " + std::to_string(before + 1), 10s)) << tmux.screen();
  }

  // The live corrections' ids and revisions: what "the store unchanged" compares.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> live() const {
    std::vector<std::pair<std::uint64_t, std::uint64_t>> out;
    for (const auto& c : robot->live.snapshot()) out.emplace_back(c.id, c.revision);
    return out;
  }

 private:
  test::TempDir dir_;
  int domain_id_;
  test::ChildProcess store_;

 public:
  Tmux tmux;
  std::unique_ptr<Robot> robot;
};

}  // namespace cdemo::tmux_test
