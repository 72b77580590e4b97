#include "cdemo/station/screen.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cdemo/core/free_space.hpp"

namespace cdemo::station {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fixed(double value, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// Left-aligned in `width` columns, always leaving one blank column after the text.
std::string pad(std::string text, std::size_t width) {
  if (text.size() >= width) text = text.substr(0, width - 1);
  text.resize(width, ' ');
  return text;
}

// The counter part of a request id: the run nonce in the high bits adds nothing
// for a person.
std::string short_id(std::uint64_t request_id) {
  return "#" + std::to_string(request_id & 0xFFFFFFFFULL);
}

std::string seconds_left(std::uint64_t deadline_ns, std::uint64_t now_ns) {
  if (deadline_ns <= now_ns) return "0.0 s";
  return fixed(static_cast<double>(deadline_ns - now_ns) * 1e-9, 1) + " s";
}

std::string point_name(core::DecisionPoint point) {
  return point == core::DecisionPoint::kAction ? "action" : "direction";
}

void header(Canvas& canvas, int row, const std::string& title) {
  canvas.fill_row(row, '-', Style::kHeader);
  canvas.text(row, 1, " " + title + " ", Style::kHeader);
}

void draw_title(Canvas& canvas, const StationModel& model) {
  canvas.fill_row(0, ' ', Style::kTitle);
  const StoreView& store = model.store();
  std::string store_text;
  if (!store.seen) {
    store_text = "store: not seen";
  } else {
    store_text = "store rev " + std::to_string(store.revision) + ", " +
                 std::to_string(store.live_count) + " live, " +
                 (store.reachable ? store.health : std::string("UNREACHABLE"));
  }
  std::size_t alive = 0;
  for (const auto& [id, robot] : model.robots()) alive += robot.alive ? 1 : 0;
  const std::string text = " cdemo teacher | " + model.teacher_id() + " | " + store_text + " | " +
                           std::to_string(alive) + "/" + std::to_string(model.robots().size()) +
                           " robots | " + std::to_string(model.queue().size()) + " pending";
  canvas.text(0, 0, text, Style::kTitle);
  if (store.seen && !store.reachable) {
    const auto at = text.find("UNREACHABLE");
    canvas.text(0, static_cast<int>(at), "UNREACHABLE", Style::kWarning);
  }
}

void draw_robots(Canvas& canvas, const StationModel& model, int top, int rows) {
  header(canvas, top, "Robots (" + std::to_string(model.robots().size()) + ")");
  int row = top + 1;
  if (model.robots().empty()) {
    canvas.text(row, 1, "no robot seen yet", Style::kDim);
    return;
  }
  int shown = 0;
  const int total = static_cast<int>(model.robots().size());
  for (const auto& [id, robot] : model.robots()) {
    if (shown == rows - 1 && total > rows) {
      canvas.text(row, 1, "+" + std::to_string(total - shown) + " more", Style::kDim);
      return;
    }
    const int heading_deg = static_cast<int>(std::lround(robot.pose_heading * 180.0 / kPi));
    std::string line =
        pad("R" + std::to_string(robot.robot_id), 4) + pad(robot.mode, 6) +
        pad(robot.fsm_state, 14) +
        pad("(" + fixed(robot.pose_x, 1) + "," + fixed(robot.pose_y, 1) + ")", 12) +
        pad(std::to_string(heading_deg) + "deg", 7) +
        pad(robot.ball_seen ? "ball(" + fixed(robot.ball_x, 1) + "," + fixed(robot.ball_y, 1) + ")"
                            : std::string("no ball"),
            13) +
        pad(robot.last_decision + "/" + robot.last_decider, 18);
    const std::string tail = robot.alive ? "t" + std::to_string(robot.trial) : "LOST";
    canvas.text(row, 1, line, robot.alive ? Style::kNormal : Style::kDim);
    canvas.text(row, 1 + static_cast<int>(line.size()), tail,
                robot.alive ? Style::kNormal : Style::kWarning);
    ++row;
    ++shown;
  }
}

void draw_queue(Canvas& canvas, const StationModel& model, int top, int rows,
                std::uint64_t now_ns) {
  const auto& queue = model.queue();
  header(canvas, top, "Queue (" + std::to_string(queue.size()) + ", oldest first)");
  if (queue.empty()) {
    canvas.text(top + 1, 1, "no pending request", Style::kDim);
    return;
  }
  const std::size_t visible = static_cast<std::size_t>(rows);
  std::size_t first = 0;
  if (model.selected_index() >= visible) first = model.selected_index() + 1 - visible;
  for (std::size_t i = first; i < queue.size() && i < first + visible; ++i) {
    const RequestView& request = queue[i];
    const bool selected = i == model.selected_index();
    std::string match = "no match";
    if (request.match) {
      match = "match " + fixed(request.match->similarity, 2) + " " +
              core::describe(request.point, request.match->choice);
    }
    const std::string line =
        std::string(selected ? "> " : "  ") +
        pad("R" + std::to_string(request.robot_id) + " " + short_id(request.request_id), 14) +
        pad(point_name(request.point), 10) + pad(request.mode, 5) +
        pad(core::describe(request.point, request.proposal), 10) + pad(match, 20) +
        seconds_left(request.deadline_ns, now_ns) + " left";
    canvas.text(top + 1 + static_cast<int>(i - first), 0, pad(line, 80),
                selected ? Style::kSelected : Style::kNormal);
  }
  if (queue.size() > first + visible) {
    canvas.text(top + rows, 70, "+" + std::to_string(queue.size() - first - visible) + " more",
                Style::kDim);
  }
}

void draw_details(Canvas& canvas, const StationModel& model, const RequestView& request, int top,
                  int left, double tau_hint, std::uint64_t now_ns) {
  (void)tau_hint;
  int row = top;
  auto line = [&](const std::string& text, Style style = Style::kNormal) {
    canvas.text(row++, left, text, style);
  };
  line("proposal: " + core::describe(request.point, request.proposal), Style::kProposal);
  if (request.match) {
    line("stored match #" + std::to_string(request.match->correction_id));
    line("  similarity " + fixed(request.match->similarity, 3) + ": " +
         core::describe(request.point, request.match->choice));
  } else {
    line("stored match: none");
    line("");
  }
  const bool behind = core::goal_behind(request.state.goal_angle);
  line("goal " +
       std::to_string(static_cast<int>(std::lround(request.state.goal_angle * 180.0 / kPi))) +
       "deg " + fixed(request.state.goal_dist, 1) + " m" + (behind ? " (behind)" : ""));
  line("deadline in " + seconds_left(request.deadline_ns, now_ns),
       request.deadline_ns < now_ns + 1000000000ULL ? Style::kWarning : Style::kNormal);
  if (request.point == core::DecisionPoint::kAction) {
    line("revise: s shoot, d dribble", Style::kDim);
    line("approve: a", Style::kDim);
  } else {
    const int cursor = model.slot_cursor();
    std::string cursor_text = "cursor: slot " + std::to_string(cursor);
    if (cursor >= 0 && static_cast<std::size_t>(cursor) < request.state.slot_dist.size()) {
      cursor_text +=
          " " + fixed(request.state.slot_dist[static_cast<std::size_t>(cursor)], 1) + " m";
    }
    line(cursor_text, Style::kCursor);
    line("<-/-> move, Enter revise, a approve", Style::kDim);
  }
  line("fan: G goal  # obstacle  P proposal", Style::kDim);
}

}  // namespace

Canvas::Canvas(int width, int height) : width_(width), height_(height) {
  if (width < 0 || height < 0) throw std::invalid_argument("Canvas: negative size");
  chars_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), ' ');
  styles_.assign(chars_.size(), Style::kNormal);
}

void Canvas::put(int row, int col, char ch, Style style) {
  if (row < 0 || row >= height_ || col < 0 || col >= width_) return;
  const auto index = static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                     static_cast<std::size_t>(col);
  chars_[index] = (ch >= 32 && ch < 127) ? ch : '?';
  styles_[index] = style;
}

void Canvas::text(int row, int col, const std::string& text, Style style) {
  for (std::size_t i = 0; i < text.size(); ++i) put(row, col + static_cast<int>(i), text[i], style);
}

void Canvas::fill_row(int row, char ch, Style style) {
  for (int col = 0; col < width_; ++col) put(row, col, ch, style);
}

char Canvas::at(int row, int col) const {
  if (row < 0 || row >= height_ || col < 0 || col >= width_) return ' ';
  return chars_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                static_cast<std::size_t>(col)];
}

Style Canvas::style_at(int row, int col) const {
  if (row < 0 || row >= height_ || col < 0 || col >= width_) return Style::kNormal;
  return styles_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                 static_cast<std::size_t>(col)];
}

std::string Canvas::row_text(int row) const {
  std::string out;
  for (int col = 0; col < width_; ++col) out.push_back(at(row, col));
  return out;
}

std::string Canvas::to_string() const {
  std::string out;
  for (int row = 0; row < height_; ++row) {
    out += row_text(row);
    out.push_back('\n');
  }
  return out;
}

void draw_fan(Canvas& canvas, int top, int left, int width, int height, const RequestView& request,
              int cursor_slot, double max_range_m) {
  const int slots = static_cast<int>(request.state.slot_dist.size());
  if (slots < 3 || height < 3 || width < 9 || !(max_range_m > 0.0)) return;
  const core::SlotFan fan(slots);
  const int robot_row = top + height - 1;
  const int robot_col = left + width / 2;
  // Rows from the robot to the outer arc; one more row holds the slot labels.
  const double radius_rows = height - 2;
  // Terminal cells are about twice as tall as wide; a little wider still fills the box.
  const double aspect = std::min(2.6, (width / 2.0 - 1.0) / (radius_rows + 1.0));
  for (int row = top; row < robot_row; ++row) {
    for (int col = left; col < left + width; ++col) {
      const double dy = robot_row - row;
      const double dx = (col - robot_col) / aspect;
      const double r = std::hypot(dx, dy);
      if (r < 0.8 || r > radius_rows + 1.5) continue;
      const double bearing = std::atan2(-dx, dy);
      const int slot = fan.slot_of(bearing);
      if (slot < 0 || slot >= slots) continue;
      const double dist = request.state.slot_dist[static_cast<std::size_t>(slot)];
      const double reach = radius_rows * std::clamp(dist / max_range_m, 0.0, 1.0);
      const bool goal = static_cast<std::size_t>(slot) < request.state.goal_flags.size() &&
                        request.state.goal_flags[static_cast<std::size_t>(slot)] != 0;
      const bool label_ring = r > radius_rows + 0.5;
      if (label_ring) {
        // Label at the centre bearing only, so adjacent labels do not smear.
        const double centre = fan.centre(slot);
        const int label_col =
            robot_col +
            static_cast<int>(std::lround(-std::sin(centre) * (radius_rows + 1.0) * aspect));
        const int label_row =
            robot_row - static_cast<int>(std::lround(std::cos(centre) * (radius_rows + 1.0)));
        if (label_col == col && label_row == row) {
          const char label = static_cast<char>(slot < 10 ? '0' + slot : 'a' + (slot - 10));
          canvas.put(row, col, label, slot == cursor_slot ? Style::kCursor : Style::kDim);
        }
        continue;
      }
      if (r > reach + 0.5) continue;
      const bool obstacle_edge = dist < max_range_m - 1e-3 && r > reach - 0.5;
      char ch = (slot % 2 == 0) ? '.' : ':';
      Style style = Style::kNormal;
      if (goal) {
        ch = 'G';
        style = Style::kGoal;
      }
      if (request.point == core::DecisionPoint::kDribbleDirection &&
          slot == request.proposal.slot) {
        ch = goal ? 'G' : 'P';
        style = Style::kProposal;
      }
      if (obstacle_edge) {
        ch = '#';
        style = Style::kObstacle;
      }
      if (slot == cursor_slot) style = Style::kCursor;
      canvas.put(row, col, ch, style);
    }
  }
  canvas.put(robot_row, robot_col, '^', Style::kTitle);
  canvas.text(robot_row, left, "R" + std::to_string(request.robot_id), Style::kDim);
  canvas.text(robot_row, left + width - 5, fixed(max_range_m, 0) + " m", Style::kDim);
}

Canvas render(const StationModel& model, int width, int height, std::uint64_t now_ns,
              double max_range_m) {
  Canvas canvas(std::max(width, 0), std::max(height, 0));
  if (width < kMinWidth || height < kMinHeight) {
    canvas.text(0, 0, "terminal too small:");
    canvas.text(1, 0,
                "need " + std::to_string(kMinWidth) + "x" + std::to_string(kMinHeight) + ", have " +
                    std::to_string(width) + "x" + std::to_string(height));
    return canvas;
  }
  draw_title(canvas, model);
  // Extra height goes to the log.
  const int robot_rows = 3;
  const int queue_rows = 3;
  const int detail_rows = 9;
  int row = 1;
  draw_robots(canvas, model, row, robot_rows);
  row += robot_rows + 1;
  draw_queue(canvas, model, row, queue_rows, now_ns);
  row += queue_rows + 1;
  const RequestView* request = model.selected();
  if (request != nullptr) {
    header(canvas, row,
           "Request R" + std::to_string(request->robot_id) + " " + short_id(request->request_id) +
               ": " + std::string(core::to_string(request->point)) + ", mode " + request->mode);
    draw_fan(canvas, row + 1, 0, 44, detail_rows, *request, model.slot_cursor(), max_range_m);
    draw_details(canvas, model, *request, row + 1, 45, 0.0, now_ns);
  } else {
    header(canvas, row, "Request");
    canvas.text(row + 1, 1, "waiting for a decision request", Style::kDim);
  }
  row += detail_rows + 1;
  const int help_row = height - 1;
  header(canvas, row, "Log");
  const int log_rows = help_row - row - 1;
  const auto& lines = model.log_lines();
  const int count = static_cast<int>(lines.size());
  for (int i = 0; i < log_rows && i < count; ++i) {
    const LogLine& line = lines[static_cast<std::size_t>(count - std::min(count, log_rows) + i)];
    canvas.text(row + 1 + i, 1, line.text, line.warning ? Style::kWarning : Style::kNormal);
  }
  canvas.fill_row(help_row, ' ', Style::kTitle);
  canvas.text(help_row, 0, kHelpLine, Style::kTitle);
  return canvas;
}

}  // namespace cdemo::station
