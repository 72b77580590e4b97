// The ncurses station driven in tmux: a real terminal of 80x24, real keystrokes, a
// real robot-side TeacherDecisionMaker in this process and a real corrections store.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <future>
#include <iostream>

#include "cdemo/core/free_space.hpp"
#include "cdemo/store_client/store_client.hpp"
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
  Tmux() : socket_("cdemo_test_" + std::to_string(getpid())) {}
  ~Tmux() { (void)run("tmux -L " + socket_ + " kill-server 2>/dev/null"); }
  Tmux(const Tmux&) = delete;
  Tmux& operator=(const Tmux&) = delete;

  bool start(const std::string& command) {
    const std::string line = "tmux -L " + socket_ +
                             " -f /dev/null new-session -d -s station -x 80 -y 24 '" + command +
                             "' && echo started";
    return run(line).find("started") != std::string::npos;
  }
  void keys(const std::string& keys) {
    (void)run("tmux -L " + socket_ + " send-keys -t station " + keys);
  }
  std::string screen() { return run("tmux -L " + socket_ + " capture-pane -p -t station"); }
  bool wait_for(const std::string& text, std::chrono::milliseconds timeout) {
    return test::wait_until([&] { return screen().find(text) != std::string::npos; }, timeout);
  }

 private:
  std::string socket_;
};

TEST(StationInTmux, ShowsARequestAndARevisionReachesTheStoreAndUndoRetractsIt) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  test::TempDir dir;
  const std::string domain = std::to_string(test::unique_domain_id());
  test::ChildProcess store(test::binary("corrections_store/corrections_store"),
                           {"--db", dir.file("store.db"), "--domain", domain}, dir.file("store"));
  Tmux tmux;
  ASSERT_TRUE(tmux.start(test::binary("teacher_station/teacher_station") + " --domain " + domain +
                         " --teacher-id alice --log-file " + dir.file("station.log")));
  ASSERT_TRUE(tmux.wait_for("cdemo teacher | alice", 10s)) << tmux.screen();

  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  dds::Participant participant(options, "robot9");
  core::DecisionConfig config;
  store_client::StoreClient client(participant, 9, config);
  store_client::LiveCorrectionSet live(participant, 9001, config, "");
  teacher_link::TeacherLinkConfig link_config;
  link_config.deadline = 30s;  // a person's time; the keystroke ends it sooner
  teacher_link::TeacherDecisionMaker maker(participant, 9, teacher_link::TeacherMode::kDemo, config,
                                           link_config, nullptr, [&](const core::Correction& c) {
                                             client.add_async(c.point, c.state, c.choice,
                                                              c.author_robot, c.teacher);
                                           });
  ASSERT_TRUE(test::wait_until([&] { return maker.teachers_matched() > 0; }, 10s));
  ASSERT_TRUE(client.wait_for_store(10s));
  std::this_thread::sleep_for(300ms);  // the station's feedback writer matches too

  behavior::DecisionContext context;
  context.point = core::DecisionPoint::kAction;
  context.state = core::make_open_state(config, 0.1F, 2.0F);
  context.state.slot_dist[4] = 1.2F;
  context.robot_id = 9;
  context.request_id = (static_cast<std::uint64_t>(getpid()) << 32) | 17;
  auto pending = std::async(std::launch::async, [&] { return maker.decide(context); });

  ASSERT_TRUE(tmux.wait_for("R9 #17", 10s)) << tmux.screen();
  ASSERT_TRUE(tmux.wait_for("proposal: shoot", 5s)) << tmux.screen();
  const std::string shown = tmux.screen();
  std::cout << "---- 80x24 screen with a pending request ----\n" << shown << "----\n";
  // The screen fits 80x24: 24 lines, none wider than 80.
  int lines = 0;
  std::size_t start = 0;
  while (start < shown.size()) {
    const auto end = shown.find('\n', start);
    const auto line =
        shown.substr(start, end == std::string::npos ? std::string::npos : end - start);
    EXPECT_LE(line.size(), 80U) << line;
    ++lines;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  EXPECT_EQ(lines, 24);
  EXPECT_NE(shown.find("a approve"), std::string::npos);

  tmux.keys("d");  // revise: dribble instead of shoot
  ASSERT_EQ(pending.wait_for(10s), std::future_status::ready);
  const auto decision = pending.get();
  EXPECT_EQ(decision.source, core::DecisionSource::kTeacher) << decision.reason;
  EXPECT_EQ(decision.final_choice.action, core::Action::kDribble);
  ASSERT_TRUE(client.wait_idle(10s));
  ASSERT_TRUE(test::wait_until([&] { return live.size() == 1; }, 10s));
  const auto stored = live.snapshot();
  ASSERT_EQ(stored.size(), 1U);
  EXPECT_EQ(stored[0].teacher, "alice");
  EXPECT_EQ(stored[0].choice.action, core::Action::kDribble);
  EXPECT_EQ(stored[0].author_robot, 9U);

  // Undo: the station retracts its teacher's last correction in the store.
  ASSERT_TRUE(tmux.wait_for("rev 1", 10s)) << tmux.screen();
  tmux.keys("u");
  EXPECT_TRUE(test::wait_until([&] { return live.size() == 0; }, 10s)) << tmux.screen();
  EXPECT_TRUE(tmux.wait_for("retracted", 10s)) << tmux.screen();

  tmux.keys("q");
  EXPECT_TRUE(test::wait_until(
      [&] { return tmux.screen().find("cdemo teacher") == std::string::npos; }, 5s));
}

}  // namespace
}  // namespace cdemo
