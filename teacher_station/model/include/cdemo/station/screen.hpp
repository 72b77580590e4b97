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
inline constexpr const char* kHelpLine =
    " a approve  s/d shoot/dribble  <-/-> slot  Enter revise slot  Tab next  u undo  q quit";

// The whole station screen for a terminal of width x height (at least 80 x 24;
// smaller gets a notice). `max_range_m` scales the fan.
[[nodiscard]] Canvas render(const StationModel& model, int width, int height, std::uint64_t now_ns,
                            double max_range_m = 4.0);

// Only the free-space fan of `request` in a box of width x height, robot at the
// bottom centre; `cursor_slot` (-1: none) is highlighted.
void draw_fan(Canvas& canvas, int top, int left, int width, int height, const RequestView& request,
              int cursor_slot, double max_range_m);

}  // namespace cdemo::station
