// Issue 27: the station's keys do what its screen says, in tmux with a real store, a
// real station and a robot-side TeacherDecisionMaker in this process. Every test here
// was seen failing against the station before issue 27 (see the commit messages).
#include <random>

#include "station_tmux.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
using tmux_test::run;
using tmux_test::Session;

bool skip_without_tmux() { return run("command -v tmux").empty(); }

// "any other key: stay" and "any key closes this" hold for keys the station has no use
// for (n, Space, z): map_key() used to drop them before the model saw them.
TEST(StationKeys, AnyUnmappedKeyClosesTheQuitQuestionAndTheHelp) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  auto pending = s.robot->ask(17);
  ASSERT_TRUE(s.tmux.wait_for("R9 #17", 10s)) << s.tmux.screen();
  for (const std::string key : {"n", "Space", "z"}) {
    s.tmux.keys("q");
    ASSERT_TRUE(s.tmux.wait_for("Quit anyway?", 5s)) << s.tmux.screen();
    s.tmux.keys(key);
    EXPECT_TRUE(s.tmux.wait_gone("Quit anyway?", 3s)) << key << " left the question up\n"
                                                      << s.tmux.screen();
    EXPECT_TRUE(s.tmux.alive());
  }
  for (const std::string key : {"Space", "n"}) {
    s.tmux.keys("?");
    ASSERT_TRUE(s.tmux.wait_for("any key closes this", 5s)) << s.tmux.screen();
    s.tmux.keys(key);
    EXPECT_TRUE(s.tmux.wait_gone("any key closes this", 3s)) << key << " left the help up\n"
                                                             << s.tmux.screen();
  }
  EXPECT_EQ(pending.wait_for(0s), std::future_status::timeout);  // nothing was answered
  s.tmux.keys("a");
  ASSERT_EQ(pending.wait_for(10s), std::future_status::ready) << s.tmux.screen();
  s.tmux.keys("q");
  EXPECT_TRUE(s.tmux.wait_ended(10s)) << s.tmux.screen();
}

// "uuqy" typed in one go used to undo once, quit at once and lose the second undo. Keys
// that arrive together are held and shown; y does them in order, and the quit among them
// waits for both retracts to be answered by the store.
TEST(StationKeys, ABurstUuqyLosesNoUndoAndDoesNotQuitSilently) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  ASSERT_NO_FATAL_FAILURE(s.revise(17));
  ASSERT_NO_FATAL_FAILURE(s.revise(18));
  const auto before = s.live();
  s.tmux.bytes("75 75 71 79");  // u u q y
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(s.tmux.alive()) << "quit at once\n" << s.logged();
  EXPECT_EQ(s.live(), before) << "a held key acted";
  ASSERT_TRUE(s.tmux.wait_for("4 keys came at once", 5s)) << s.tmux.screen();
  std::cout << s.tmux.screen();
  s.tmux.keys("y");  // do them: undo, undo, quit (nothing pending)
  ASSERT_TRUE(s.tmux.wait_ended(15s)) << s.tmux.screen();
  ASSERT_TRUE(test::wait_until([&] { return s.robot->live.size() == 0; }, 10s))
      << s.robot->live.size() << " still live\n"
      << s.logged();
  const std::string logged = s.logged();
  for (const auto& [id, revision] : before) {
    const auto retracted = logged.find("correction " + std::to_string(id) + " retracted");
    EXPECT_NE(retracted, std::string::npos) << logged;
    EXPECT_LT(retracted, logged.find("quit with")) << "quit before the store answered\n" << logged;
  }
}

// A bracketed paste of one key is still a paste: it is held, not done.
TEST(StationKeys, ABracketedPasteIsHeldEvenForOneKey) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  ASSERT_NO_FATAL_FAILURE(s.revise(17));
  const auto before = s.live();
  s.tmux.paste("u");
  ASSERT_TRUE(s.tmux.wait_for("1 key came at once", 5s)) << s.tmux.screen();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(s.live(), before);
  s.tmux.keys("n");  // any key but y: dropped
  ASSERT_TRUE(s.tmux.wait_gone("None was done", 5s)) << s.tmux.screen();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(s.live(), before);
  EXPECT_NE(s.logged().find("dropped"), std::string::npos) << s.logged();
}

// 200 random keys in one go (all the station's keys among them) change nothing: not the
// store, not the pending request; n drops them, and then the station works as before.
TEST(StationKeys, TwoHundredRandomKeysInOneGoChangeNothingUnconfirmed) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  ASSERT_NO_FATAL_FAILURE(s.revise(17));
  ASSERT_NO_FATAL_FAILURE(s.revise(18));
  s.tmux.keys("h");  // the history open, so that x and r reach their entries
  ASSERT_TRUE(s.tmux.wait_for("HISTORY:", 5s)) << s.tmux.screen();
  auto pending = s.robot->ask(19);
  ASSERT_TRUE(s.tmux.wait_for("1 pending", 10s)) << s.tmux.screen();
  const auto before = s.live();
  // The station's keys (a s d u x r h q y j k ? Enter Tab Space, the arrows as the
  // terminal sends them in keypad mode) and others.
  const std::vector<std::string> keys{
      "61", "73", "64", "75", "78", "72", "68", "71",       "79",       "6a",       "6b",
      "3f", "0d", "09", "20", "6e", "7a", "31", "1b 4f 44", "1b 4f 43", "1b 4f 41", "1b 4f 42"};
  std::mt19937 random(27);
  std::string burst;
  for (int i = 0; i < 200; ++i) burst += keys[random() % keys.size()] + " ";
  s.tmux.bytes(burst);
  std::this_thread::sleep_for(1500ms);
  ASSERT_TRUE(s.tmux.alive()) << "the burst quit the station\n" << s.logged();
  EXPECT_EQ(s.live(), before) << "the store changed\n" << s.logged();
  EXPECT_EQ(pending.wait_for(0s), std::future_status::timeout) << "the request was answered";
  ASSERT_TRUE(s.tmux.wait_for("came at once", 5s)) << s.tmux.screen();
  std::cout << s.tmux.screen();
  s.tmux.keys("n");
  ASSERT_TRUE(s.tmux.wait_gone("None was done", 5s)) << s.tmux.screen();
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(s.live(), before) << "the store changed";
  EXPECT_EQ(pending.wait_for(0s), std::future_status::timeout) << "the request was answered";
  EXPECT_TRUE(s.tmux.alive());
  s.tmux.keys("Escape");  // back to the queue
  ASSERT_TRUE(s.tmux.wait_gone("HISTORY:", 5s)) << s.tmux.screen();
  s.tmux.keys("a");
  ASSERT_EQ(pending.wait_for(10s), std::future_status::ready) << s.tmux.screen();
}

// r on a retracted entry stored a new duplicate each time. Now the entry says "redone
// as #N" and r there does nothing.
TEST(StationKeys, RedoTwiceStoresOneCorrection) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  ASSERT_NO_FATAL_FAILURE(s.revise(17));
  s.tmux.keys("h");
  ASSERT_TRUE(s.tmux.wait_for("HISTORY:", 5s)) << s.tmux.screen();
  s.tmux.keys("x");
  ASSERT_TRUE(test::wait_until([&] { return s.robot->live.size() == 0; }, 10s));
  ASSERT_TRUE(s.tmux.wait_for("retracted", 10s)) << s.tmux.screen();
  std::this_thread::sleep_for(300ms);
  s.tmux.keys("r");
  ASSERT_TRUE(test::wait_until([&] { return s.robot->live.size() == 1; }, 10s));
  const std::string redone = "redone as #" + std::to_string(s.robot->live.snapshot().at(0).id);
  ASSERT_TRUE(s.tmux.wait_for(redone, 10s)) << s.tmux.screen();
  std::this_thread::sleep_for(300ms);
  s.tmux.keys("r");
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(s.robot->live.size(), 1U) << s.tmux.screen();
  EXPECT_NE(s.tmux.screen().find(redone), std::string::npos) << s.tmux.screen();
}

// Below 80x24 "keys do nothing" holds for q too (it used to arm the quit question,
// which showed once the window grew again).
TEST(StationKeys, AtATooSmallWindowNoKeyActs) {
  if (skip_without_tmux()) GTEST_SKIP() << "tmux is not installed";
  Session s(80, 24);
  ASSERT_NO_FATAL_FAILURE(s.start());
  auto pending = s.robot->ask(17);
  ASSERT_TRUE(s.tmux.wait_for("R9 #17", 10s)) << s.tmux.screen();
  s.tmux.resize(60, 20);
  ASSERT_TRUE(s.tmux.wait_for("terminal too small", 5s)) << s.tmux.screen();
  for (const std::string key : {"a", "h", "?", "d", "q"}) {  // q last: nothing closes it
    s.tmux.keys(key);
    std::this_thread::sleep_for(200ms);
  }
  s.tmux.resize(80, 24);
  ASSERT_TRUE(s.tmux.wait_for("R9 #17", 5s)) << s.tmux.screen();
  std::this_thread::sleep_for(500ms);
  const std::string screen = s.tmux.screen();
  EXPECT_EQ(screen.find("Quit anyway?"), std::string::npos) << screen;
  EXPECT_EQ(screen.find("any key closes this"), std::string::npos) << screen;
  EXPECT_EQ(screen.find("HISTORY:"), std::string::npos) << screen;
  EXPECT_EQ(pending.wait_for(0s), std::future_status::timeout) << "a key answered";
  s.tmux.keys("a");
  ASSERT_EQ(pending.wait_for(10s), std::future_status::ready) << s.tmux.screen();
}

}  // namespace
}  // namespace cdemo
