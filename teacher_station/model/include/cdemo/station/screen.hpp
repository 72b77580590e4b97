#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cdemo/station/station_model.hpp"

namespace cdemo::station {

enum class Style : std::uint8_t {
  kNormal,
  kTitle,
  kHeader,
  kSelected,
  kWarning,
  kGoal,
  kCursor,
  kProposal,
  kObstacle,
  kDim,
  kBall,
  kRobot,
  kGood,
};

// A character grid with a style per cell: what the terminal shows, built without a
// terminal so that layouts can be tested. ASCII only, for any SSH terminal.
class Canvas {
 public:
  // Throws std::invalid_argument for a negative size.
  Canvas(int width, int height);

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  // Writes `text` from (row, col), clipped at the right edge; outside the grid is ignored.
  void text(int row, int col, const std::string& text, Style style = Style::kNormal);
  void put(int row, int col, char ch, Style style = Style::kNormal);
  void fill_row(int row, char ch, Style style);
  [[nodiscard]] char at(int row, int col) const;
  [[nodiscard]] Style style_at(int row, int col) const;
  [[nodiscard]] std::string row_text(int row) const;
  // Every row joined with newlines.
  [[nodiscard]] std::string to_string() const;

 private:
  int width_;
  int height_;
  std::vector<char> chars_;
  std::vector<Style> styles_;
};

inline constexpr int kMinWidth = 80;
inline constexpr int kMinHeight = 24;
// The help line at 80 columns (wider terminals get a longer one).
inline constexpr const char* kHelpLine =
    " a approve s/d revise <-/->,Enter slot Tab next h history u undo ? help q quit";

// Every key, for the ? overlay (and docs/teacher_station.md).
[[nodiscard]] const std::vector<std::string>& help_lines();

// The whole station screen for a terminal of width x height (at least 80 x 24;
// smaller gets a notice). `max_range_m` scales the fan.
[[nodiscard]] Canvas render(const StationModel& model, int width, int height, std::uint64_t now_ns,
                            double max_range_m = 4.0);

// The free-space fan of `request` unrolled into bars, one column per slot, the
// robot's left (slot N-1) on the left, in a box of width x height: bar height is
// the free distance, `#` the obstacle that ends a slot, G the goal slots, and under
// the bars the slot numbers, P the proposal and ^ the cursor (`cursor_slot`, -1: none).
void draw_fan(Canvas& canvas, int top, int left, int width, int height, const RequestView& request,
              int cursor_slot, double max_range_m);

// A top-down view of the field as the robot believes it: its pose (R) and ball
// estimate (o) from its status, the obstacles its free-space scan sees (D) placed
// with that pose, the opponent goal (G) and the proposal (*) and cursor (+) as rays.
void draw_field(Canvas& canvas, int top, int left, int width, int height,
                const RequestView& request, const RobotView* robot, int cursor_slot,
                double max_range_m);

}  // namespace cdemo::station
