// The two pictures of a request: the fan unrolled into bars, and the field from above.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cdemo/core/free_space.hpp"
#include "cdemo/geometry/field.hpp"
#include "cdemo/station/screen.hpp"

namespace cdemo::station {
namespace {

std::string fixed(double value, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

char slot_char(int slot) { return static_cast<char>(slot < 10 ? '0' + slot : 'a' + (slot - 10)); }

bool goal_slot(const RequestView& request, int slot) {
  const auto u = static_cast<std::size_t>(slot);
  return u < request.state.goal_flags.size() && request.state.goal_flags[u] != 0;
}

// Maps field coordinates (x towards the opponent goal, y left) into a box.
struct FieldFrame {
  int top = 0;
  int left = 0;
  int width = 0;
  int height = 0;
  double x_min = 0.0;
  double x_max = 0.0;
  double y_min = 0.0;
  double y_max = 0.0;

  [[nodiscard]] int col(double x) const {
    return left + static_cast<int>(std::lround((x - x_min) / (x_max - x_min) * (width - 1)));
  }
  [[nodiscard]] int row(double y) const {
    return top + static_cast<int>(std::lround((y_max - y) / (y_max - y_min) * (height - 1)));
  }
  [[nodiscard]] bool inside(int r, int c) const {
    return r >= top && r < top + height && c >= left && c < left + width;
  }
};

void draw_ray(Canvas& canvas, const FieldFrame& frame, double x, double y, double bearing,
              double length, char ch, Style style) {
  const double step = std::min((frame.x_max - frame.x_min) / frame.width,
                               (frame.y_max - frame.y_min) / frame.height) /
                      2.0;
  for (double d = 0.15; d <= length; d += step) {
    const int r = frame.row(y + d * std::sin(bearing));
    const int c = frame.col(x + d * std::cos(bearing));
    if (frame.inside(r, c) && canvas.at(r, c) == ' ') canvas.put(r, c, ch, style);
  }
}

void draw_pitch(Canvas& canvas, const FieldFrame& frame, const geometry::FieldGeometry& field) {
  const double hl = field.half_length();
  const double hw = field.half_width();
  for (int c = frame.col(std::max(frame.x_min, -hl)); c <= frame.col(hl); ++c) {
    canvas.put(frame.row(hw), c, '-', Style::kDim);
    canvas.put(frame.row(-hw), c, '-', Style::kDim);
  }
  for (int r = frame.row(hw); r <= frame.row(-hw); ++r) {
    canvas.put(r, frame.col(hl), '|', Style::kDim);
    if (frame.x_min < 0.0) canvas.put(r, frame.col(0.0), ':', Style::kDim);
    if (frame.x_min <= -hl) canvas.put(r, frame.col(-hl), '|', Style::kDim);
  }
  const int goal_top = frame.row(field.goal_width / 2.0);
  const int goal_bottom = frame.row(-field.goal_width / 2.0);
  for (int r = goal_top; r <= goal_bottom; ++r) {
    for (int c = frame.col(hl); c <= frame.col(hl + field.goal_depth); ++c) {
      canvas.put(r, c, 'G', Style::kGoal);
    }
  }
}

}  // namespace

void draw_fan(Canvas& canvas, int top, int left, int width, int height, const RequestView& request,
              int cursor_slot, double max_range_m) {
  const int slots = static_cast<int>(request.state.slot_dist.size());
  const int axis = 5;
  if (slots < 1 || height < 4 || !(max_range_m > 0.0)) return;
  const int cell = std::clamp((width - axis) / slots, 2, 5);
  const bool numbers = cell >= 3;
  const bool distances = cell >= 4 && height >= 7;
  const int bars = height - 2 - (distances ? 1 : 0);
  const int bottom = top + bars - 1;
  canvas.text(top, left, fixed(max_range_m, 0) + " m", Style::kDim);
  canvas.text(bottom, left, "0 m", Style::kDim);
  const bool direction = request.point == core::DecisionPoint::kDribbleDirection;
  for (int slot = 0; slot < slots; ++slot) {
    const int col = left + axis + (slots - 1 - slot) * cell;
    const double dist = request.state.slot_dist[static_cast<std::size_t>(slot)];
    const bool blocked = dist < max_range_m - 1e-3;
    const bool goal = goal_slot(request, slot);
    // Row i (from the bottom) stands for the distances [i, i + 1) * range / bars: the
    // obstacle's # sits in the row of its distance, the free space below it. A blocked
    // goal slot keeps one G under its # however close the obstacle (at 0.8 m it used to
    // be a lone # on the 0 m row, and the goal slot did not show).
    const int obstacle_row =
        std::clamp(static_cast<int>(std::floor(dist / max_range_m * bars)), goal ? 1 : 0, bars - 1);
    const int h = blocked ? obstacle_row + 1 : bars;
    const bool proposed = direction && slot == request.proposal.slot;
    const bool offered = !direction || request.offers(slot);
    for (int i = 0; i < h; ++i) {
      const bool end = blocked && i == h - 1;
      char ch = end ? '#' : (goal ? 'G' : '.');
      Style style = end ? Style::kObstacle : (goal ? Style::kGoal : Style::kNormal);
      if (slot == cursor_slot) style = Style::kCursor;
      for (int k = 0; k < std::max(1, cell - 1); ++k) canvas.put(bottom - i, col + k, ch, style);
    }
    const std::string label = numbers ? std::to_string(slot) : std::string(1, slot_char(slot));
    canvas.text(bottom + 1, col, label,
                slot == cursor_slot ? Style::kCursor : (offered ? Style::kNormal : Style::kDim));
    std::string mark = proposed ? "P" : "";
    if (slot == cursor_slot) mark += "^";
    canvas.text(bottom + 2, col, mark, proposed ? Style::kProposal : Style::kCursor);
    if (distances) canvas.text(bottom + 3, col, fixed(dist, 1), Style::kDim);
  }
  canvas.text(bottom + 1, left, "slot", Style::kDim);
  if (distances) canvas.text(bottom + 3, left, "m", Style::kDim);
}

void draw_field(Canvas& canvas, int top, int left, int width, int height,
                const RequestView& request, const RobotView* robot, int cursor_slot,
                double max_range_m) {
  if (width < 10 || height < 4) return;
  const geometry::FieldGeometry field;
  if (robot == nullptr) {
    canvas.text(top + height / 2, left + 1, "no robot status yet: no pose", Style::kDim);
    return;
  }
  const double x = robot->pose_x;
  const double y = robot->pose_y;
  const double heading = robot->pose_heading;
  FieldFrame frame{top, left, width, height, 0.0, 0.0, 0.0, 0.0};
  // The part of the field between the robot and the goal, the goal included.
  frame.x_min = std::clamp(std::min<double>(x, robot->ball_x) - 0.8, -field.half_length() - 0.1,
                           field.half_length() - 1.5);
  frame.x_max = field.half_length() + field.goal_depth + 0.1;
  frame.y_min = -field.half_width() - 0.1;
  frame.y_max = field.half_width() + 0.1;
  draw_pitch(canvas, frame, field);
  const core::SlotFan fan(std::max(3, static_cast<int>(request.state.slot_dist.size())));
  const double inner = 0.15;  // an obstacle this near the lines is the field edge
  for (int slot = 0; slot < static_cast<int>(request.state.slot_dist.size()); ++slot) {
    const double dist = request.state.slot_dist[static_cast<std::size_t>(slot)];
    if (dist >= max_range_m - 1e-3) continue;
    const double bearing = heading + fan.centre(slot);
    const double ox = x + (dist + 0.1) * std::cos(bearing);
    const double oy = y + (dist + 0.1) * std::sin(bearing);
    const bool edge =
        std::abs(oy) > field.half_width() - inner || std::abs(ox) > field.half_length() - inner;
    if (edge) continue;
    const int r = frame.row(oy);
    const int c = frame.col(ox);
    if (frame.inside(r, c)) canvas.put(r, c, 'D', Style::kObstacle);
  }
  const bool direction = request.point == core::DecisionPoint::kDribbleDirection;
  if (direction && request.proposal.slot >= 0 && request.proposal.slot < fan.count()) {
    const auto slot = static_cast<std::size_t>(request.proposal.slot);
    draw_ray(canvas, frame, x, y, heading + fan.centre(request.proposal.slot),
             std::clamp(static_cast<double>(request.state.slot_dist[slot]), 0.6, 1.5), '*',
             Style::kProposal);
  } else if (!direction && request.proposal.action == core::Action::kShoot) {
    draw_ray(canvas, frame, x, y, heading + request.state.goal_angle, request.state.goal_dist, '*',
             Style::kProposal);
  }
  if (direction && cursor_slot >= 0 && cursor_slot != request.proposal.slot &&
      cursor_slot < fan.count()) {
    draw_ray(canvas, frame, x, y, heading + fan.centre(cursor_slot),
             std::clamp(static_cast<double>(
                            request.state.slot_dist[static_cast<std::size_t>(cursor_slot)]),
                        0.6, 1.5),
             '+', Style::kCursor);
  }
  const int rr = frame.row(y);
  const int rc = frame.col(x);
  if (robot->ball_seen) {
    int br = frame.row(robot->ball_y);
    int bc = frame.col(robot->ball_x);
    if (br == rr && bc == rc) bc += std::cos(heading) >= 0.0 ? 1 : -1;  // keep both visible
    if (frame.inside(br, bc)) canvas.put(br, bc, 'o', Style::kBall);
  }
  if (frame.inside(rr, rc)) canvas.put(rr, rc, 'R', Style::kRobot);
}

}  // namespace cdemo::station
