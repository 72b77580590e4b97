// Issue 27: nothing on the station's screen is cut, at 80x24 and 100x30, in tmux with a
// real store, a real station and a robot-side TeacherDecisionMaker in this process.
#include <cmath>

#include "station_tmux.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
using tmux_test::expect_fits;
using tmux_test::lines_of;
using tmux_test::run;
using tmux_test::Session;

std::string trimmed(std::string line) {
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

// The line holding `text`, or "" (and a failure) when none does.
std::string line_with(const std::string& screen, const std::string& text) {
  for (const auto& line : lines_of(screen)) {
    if (line.find(text) != std::string::npos) return trimmed(line);
  }
  ADD_FAILURE() << "no line holds '" << text << "'\n" << screen;
  return {};
}

bool ends_with(const std::string& line, const std::string& tail) {
  return line.size() >= tail.size() &&
         line.compare(line.size() - tail.size(), tail.size(), tail) == 0;
}

// A line cut at the right edge reaches the last column; only the pane headers' dashes
// and the field's goal may.
void expect_no_line_reaches_the_edge(const std::string& screen, int width) {
  for (const auto& line : lines_of(screen)) {
    if (static_cast<int>(line.size()) < width) continue;
    const char last = line[static_cast<std::size_t>(width - 1)];
    EXPECT_TRUE(last == ' ' || last == '-' || last == 'G' || last == '|') << "cut: " << line;
  }
}

void show(const std::string& what, int width, int height, const std::string& screen) {
  std::cout << "---- " << width << "x" << height << ": " << what << " ----\n" << screen << "----\n";
}

// The screen as it is now, shown in the test's output, of exactly width x height with no
// line cut.
std::string whole_screen(Session& s, const std::string& what, int width, int height) {
  const std::string screen = s.tmux.screen();
  show(what, width, height, screen);
  expect_fits(screen, width, height);
  expect_no_line_reaches_the_edge(screen, width);
  return screen;
}

class StationLayout : public ::testing::TestWithParam<std::pair<int, int>> {};

// The three lines the issue found cut at 80 columns, the dribble reason that pushed the
// slots line off, and the robot's heading, which 80 columns did not show.
TEST_P(StationLayout, NoLineIsCutOnTheActionDirectionAndHistoryScreens) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  const auto [width, height] = GetParam();
  Session s(width, height);
  ASSERT_NO_FATAL_FAILURE(s.start(0.3));  // heading 17deg

  // An action request with the goal behind the robot.
  auto behind = s.robot->ask_in(21, core::DecisionPoint::kAction,
                                core::make_open_state(s.robot->config, 1.64F, 2.7F));
  ASSERT_TRUE(s.tmux.wait_for("R9 #21", 10s)) << s.tmux.screen();
  ASSERT_TRUE(s.tmux.wait_for("(behind)", 5s)) << s.tmux.screen();
  std::string screen = whole_screen(s, "an action request, the goal behind", width, height);
  EXPECT_TRUE(ends_with(line_with(screen, "goal 94deg 2.7 m (behind)"), "d dribble")) << screen;
  EXPECT_NE(line_with(screen, "Request R9 #21").find(" left "), std::string::npos) << screen;
  EXPECT_NE(screen.find("heading 17deg"), std::string::npos) << screen;
  s.tmux.press("a");
  ASSERT_EQ(behind.wait_for(10s), std::future_status::ready) << s.tmux.screen();

  // A dribble direction: the reason is long, the slots line must stay; the cursor on
  // slot 11 (b), the line that ran into the time left.
  auto direction = s.robot->ask_direction(22);
  ASSERT_TRUE(s.tmux.wait_for("R9 #22", 10s)) << s.tmux.screen();
  ASSERT_TRUE(s.tmux.wait_for("proposal: slot", 5s)) << s.tmux.screen();
  screen = s.tmux.screen();
  EXPECT_TRUE(ends_with(line_with(screen, "= proposal"), "Enter approves")) << screen;
  for (int i = 0; i < 9; ++i) s.tmux.press("Left");
  ASSERT_TRUE(s.tmux.wait_for("11 (b)", 5s)) << s.tmux.screen();
  screen = whole_screen(s, "a dribble-direction request, cursor on slot 11", width, height);
  EXPECT_TRUE(ends_with(line_with(screen, "11 (b)"), "Enter revises")) << screen;
  EXPECT_NE(screen.find("only)"), std::string::npos) << screen;  // the reason's end, wrapped
  EXPECT_NE(screen.find("slots 14..0 now"), std::string::npos) << screen;
  EXPECT_NE(line_with(screen, "Request R9 #22").find(" left "), std::string::npos) << screen;
  s.tmux.press("Enter");
  ASSERT_EQ(direction.wait_for(10s), std::future_status::ready) << s.tmux.screen();
  ASSERT_TRUE(s.robot->client.wait_idle(10s));

  // The history, and the warning its unknown keys give.
  ASSERT_TRUE(s.tmux.wait_for("stored 1", 10s)) << s.tmux.screen();
  s.tmux.press("h");
  ASSERT_TRUE(s.tmux.wait_for("HISTORY:", 5s)) << s.tmux.screen();
  s.tmux.press("a");
  ASSERT_TRUE(s.tmux.wait_for("history keys:", 5s)) << s.tmux.screen();
  screen = whole_screen(s, "the history after a key it does not use", width, height);
  EXPECT_TRUE(ends_with(line_with(screen, "history keys:"), "h or Esc back")) << screen;
}

// A goal slot blocked at 0.8 m was a lone # on the "0 m" row, with no G in the fan.
TEST_P(StationLayout, ABlockedGoalSlotShowsItsGoalUnderTheObstacle) {
  if (run("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed";
  const auto [width, height] = GetParam();
  Session s(width, height);
  ASSERT_NO_FATAL_FAILURE(s.start());
  auto state = core::make_open_state(s.robot->config, 0.0F, 2.0F);
  state.slot_dist[7] = 0.8F;
  ASSERT_NE(state.goal_flags[7], 0);
  auto pending = s.robot->ask_in(23, core::DecisionPoint::kAction, state);
  ASSERT_TRUE(s.tmux.wait_for("R9 #23", 10s)) << s.tmux.screen();
  const std::string screen = s.tmux.screen();
  const auto lines = lines_of(screen);
  // The fan's label row ("slot e d c ... 0" or "slot 14 13 ... 0") and slot 7's column.
  std::size_t label_row = 0;
  std::size_t column = std::string::npos;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("slot ", 0) == 0) {
      label_row = i;
      const auto eight = lines[i].find(" 8 ");
      column = lines[i].find('7', eight == std::string::npos ? 0 : eight);
      break;
    }
  }
  ASSERT_NE(column, std::string::npos) << screen;
  std::string bar;  // slot 7's bar, bottom up
  for (std::size_t r = label_row; r-- > 0 && r + 12 > label_row;) {
    bar.push_back(column < lines[r].size() ? lines[r][column] : ' ');
  }
  show("a goal slot blocked at 0.8 m", width, height, screen);
  // G from the bottom up to the obstacle's row, then the #.
  const auto obstacle = bar.find_first_not_of('G');
  EXPECT_GT(obstacle, 0U) << "slot 7 bottom up: '" << bar << "'\n" << screen;
  ASSERT_NE(obstacle, std::string::npos) << "slot 7 bottom up: '" << bar << "'\n" << screen;
  EXPECT_EQ(bar[obstacle], '#') << "slot 7 bottom up: '" << bar << "'\n" << screen;
  s.tmux.press("a");
  ASSERT_EQ(pending.wait_for(10s), std::future_status::ready) << s.tmux.screen();
}

INSTANTIATE_TEST_SUITE_P(Sizes, StationLayout,
                         ::testing::Values(std::pair{80, 24}, std::pair{100, 30}),
                         [](const auto& info) {
                           return std::to_string(info.param.first) + "x" +
                                  std::to_string(info.param.second);
                         });

}  // namespace
}  // namespace cdemo
