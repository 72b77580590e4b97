#include "cdemo/station/screen.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cdemo/core/free_space.hpp"

namespace cdemo::station {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kHistoryPaneWidth = 50;  // beside the request from 130 columns
// The fan and the field need this many rows; the request's text gets the rest.
constexpr int kMinPictureRows = 5;

std::string fixed(double value, int decimals) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// Left-aligned in `width` columns, always leaving one blank column after the text.
std::string pad(std::string text, std::size_t width) {
  if (width == 0) return {};
  if (text.size() >= width) text = text.substr(0, width - 1);
  text.resize(width, ' ');
  return text;
}

std::string clock_text(double seconds) {
  char buffer[32];
  const int whole = static_cast<int>(std::max(0.0, seconds));
  std::snprintf(buffer, sizeof buffer, "%d:%02d", whole / 60, whole % 60);
  return buffer;
}

// "1:05 left", "4.2 s left" in the last ten seconds.
std::string time_left(std::uint64_t deadline_ns, std::uint64_t now_ns) {
  if (deadline_ns <= now_ns) return "0.0 s left";
  const double s = static_cast<double>(deadline_ns - now_ns) * 1e-9;
  return (s < 10.0 ? fixed(s, 1) + " s" : clock_text(s)) + " left";
}

std::string point_name(core::DecisionPoint point) {
  return point == core::DecisionPoint::kAction ? "action" : "direction";
}

int degrees(double radians) { return static_cast<int>(std::lround(radians * 180.0 / kPi)); }

// The slots as one digit each (metres, rounded down), the robot's left first.
std::string slot_digits(const core::ObservedState& state) {
  std::string out;
  for (auto it = state.slot_dist.rbegin(); it != state.slot_dist.rend(); ++it) {
    out.push_back(static_cast<char>('0' + std::clamp(static_cast<int>(*it), 0, 9)));
  }
  return out;
}

void header(Canvas& canvas, int row, int left, int width, const std::string& title) {
  for (int col = left; col < left + width; ++col) canvas.put(row, col, '-', Style::kHeader);
  canvas.text(row, left + 1,
              pad(" " + title + " ", static_cast<std::size_t>(width - 1))
                  .substr(0, static_cast<std::size_t>(std::max(0, width - 2))),
              Style::kHeader);
}

// `text` broken into lines of at most `width` characters, at spaces where it can be.
std::vector<std::string> wrap(const std::string& text, int width) {
  std::vector<std::string> out;
  std::size_t start = 0;
  const auto w = static_cast<std::size_t>(std::max(1, width));
  while (start < text.size()) {
    std::size_t len = std::min(w, text.size() - start);
    if (start + len < text.size()) {
      const auto space = text.rfind(' ', start + len);
      if (space != std::string::npos && space > start) len = space - start;
    }
    out.push_back(text.substr(start, len));
    start += len;
    while (start < text.size() && text[start] == ' ') ++start;
  }
  return out;
}

// Where the store keeps the corrections, at a level of detail: 3 the engine, its file
// or endpoints and the gateway; 2 without the location; 1 the engine alone; 0 nothing
// (but a lost etcd quorum, which always shows).
std::string store_where(const StoreView& store, int detail) {
  if (store.engine.empty()) return {};  // an older store
  const std::string quorum = store.quorum ? "" : " NO QUORUM";
  if (detail == 0) return quorum.empty() ? "" : ", " + store.engine + quorum;
  std::string out = ", " + store.engine + quorum;
  if (detail >= 3 && !store.location.empty()) out += " " + store.location;
  if (detail >= 2 && !store.gateway.empty()) out += " via " + store.gateway;
  return out;
}

std::string store_summary(const StoreView& store, int detail) {
  if (!store.seen) return "store: not seen";
  return "store rev " + std::to_string(store.revision) + ", " + std::to_string(store.live_count) +
         " live, " + (store.reachable ? store.health : std::string("UNREACHABLE")) +
         store_where(store, detail);
}

void draw_title(Canvas& canvas, const StationModel& model) {
  canvas.fill_row(0, ' ', Style::kTitle);
  const StoreView& store = model.store();
  std::size_t alive = 0;
  for (const auto& [id, robot] : model.robots()) {
    alive += robot.alive && !StationModel::finished(robot) ? 1 : 0;
  }
  const std::string robots = std::to_string(alive) + "/" + std::to_string(model.robots().size());
  const std::string pending = std::to_string(model.queue().size()) + " pending";
  // The most detail that fits: the store's location and gateway go first, then the
  // long labels (large counts at 80 columns).
  std::string text;
  for (int detail = 3; detail >= -1; --detail) {
    std::string store_text = store_summary(store, std::max(detail, 0));
    if (detail >= 0) {
      text = " cdemo teacher | " + model.teacher_id() + " | " + store_text + " | " + robots +
             " robots | " + pending;
    } else {
      if (store.seen) store_text.erase(0, std::string("store ").size());
      text = " cdemo | " + model.teacher_id() + " | " + store_text + " | " + robots + " robots | " +
             pending;
    }
    if (static_cast<int>(text.size()) < canvas.width()) break;
  }
  canvas.text(0, 0, text, Style::kTitle);
  for (const char* warning : {"UNREACHABLE", "NO QUORUM"}) {
    const auto at = text.find(warning);
    if (at != std::string::npos) canvas.text(0, static_cast<int>(at), warning, Style::kWarning);
  }
}

// "goals 2/3, last out 0:45, fouls 1": from the trial results this station saw, or from
// the robot's own tallies when it counted more (this station started later).
std::string trial_summary(const std::vector<TrialView>& trials, const RobotView& robot) {
  if (robot.trials_ended > trials.size()) {
    return "goals " + std::to_string(robot.goals) + "/" + std::to_string(robot.trials_ended) +
           (robot.last_outcome.empty()
                ? std::string()
                : ", last " + robot.last_outcome + " " + clock_text(robot.last_time_s)) +
           (robot.fouls > 0 ? ", fouls " + std::to_string(robot.fouls) : "");
  }
  if (trials.empty()) return "no trial ended yet";
  int goals = 0;
  std::uint32_t fouls = 0;
  for (const auto& t : trials) {
    goals += t.outcome == "goal" ? 1 : 0;
    fouls += t.fouls;
  }
  const TrialView& last = trials.back();
  return "goals " + std::to_string(goals) + "/" + std::to_string(trials.size()) + ", last " +
         last.outcome + " " + clock_text(last.time_s) +
         (fouls > 0 ? ", fouls " + std::to_string(fouls) : "");
}

std::string robot_line(const StationModel& model, const RobotView& robot, int width) {
  std::string summary = trial_summary(model.trials(robot.robot_id), robot);
  const AnswerResult* answer = model.last_answer(robot.robot_id);
  const bool answered = answer != nullptr && !answer->result.empty();
  // Below 120 columns the longest state is shortened, so that the tallies fit 80.
  const bool narrow = width < 120;
  const std::string state = narrow && robot.fsm_state == "select_dribble_direction"
                                ? std::string("select_direction")
                                : robot.fsm_state;
  std::string line = pad("R" + std::to_string(robot.robot_id), 5) + pad(robot.mode, 6) +
                     pad(state, narrow ? 17 : 25) +
                     pad("trial " + std::to_string(robot.trial + 1), 9);
  if (narrow && answered) {
    // At 80 columns what came of the latest answer takes the place of the last outcome.
    summary = model.trials(robot.robot_id).empty() && robot.trials_ended == 0
                  ? "goals 0/0"
                  : summary.substr(0, summary.find(','));
    return line + summary + " | #" + std::to_string(answer->request_id & 0xFFFFFFFFULL) + " " +
           core::describe(answer->point, answer->choice) + ": " + answer->short_result;
  }
  line += summary;
  if (width >= 120) {
    line =
        pad(line, 78) + "pose (" + fixed(robot.pose_x, 1) + "," + fixed(robot.pose_y, 1) + ") " +
        std::to_string(degrees(robot.pose_heading)) + "deg  " +
        (robot.ball_seen ? "ball (" + fixed(robot.ball_x, 1) + "," + fixed(robot.ball_y, 1) + ")"
                         : std::string("no ball")) +
        (answered ? "  answer #" + std::to_string(answer->request_id & 0xFFFFFFFFULL) + " " +
                        core::describe(answer->point, answer->choice) + ": " + answer->short_result
                  : (robot.last_decision.empty()
                         ? std::string()
                         : "  last " + robot.last_decision + " (" + robot.last_decider + ")"));
  }
  return line;
}

void draw_robots(Canvas& canvas, const StationModel& model, int top, int rows, int width) {
  header(canvas, top, 0, width, "Robots (" + std::to_string(model.robots().size()) + ")");
  if (model.robots().empty()) {
    canvas.text(top + 1, 1, "no robot seen yet", Style::kDim);
    return;
  }
  int row = top + 1;
  int shown = 0;
  const int total = static_cast<int>(model.robots().size());
  for (const auto& [id, robot] : model.robots()) {
    if (shown == rows - 1 && total > rows) {
      canvas.text(row, 1, "+" + std::to_string(total - shown) + " more", Style::kDim);
      return;
    }
    const bool done = StationModel::finished(robot);
    const std::string tail = done ? "FINISHED" : (robot.alive ? "" : "LOST");
    const std::string line = robot_line(model, robot, width);
    const int room = width - 2 - static_cast<int>(tail.size()) - 1;
    canvas.text(row, 1, pad(line, static_cast<std::size_t>(std::max(0, room))),
                robot.alive || done ? Style::kNormal : Style::kDim);
    canvas.text(row, width - 1 - static_cast<int>(tail.size()), tail,
                done ? Style::kGood : Style::kWarning);
    ++row;
    ++shown;
  }
}

std::string match_short(const RequestView& request) {
  if (!request.match) return "no match";
  return "match " + fixed(request.match->similarity, 2) + (request.would_reuse ? " reuse " : " ") +
         core::describe(request.point, request.match->choice);
}

void draw_queue(Canvas& canvas, const StationModel& model, int top, int rows, int width,
                std::uint64_t now_ns) {
  const auto& queue = model.queue();
  header(canvas, top, 0, width, "Queue (" + std::to_string(queue.size()) + ", oldest first)");
  if (queue.empty()) {
    canvas.text(top + 1, 1, "no pending request", Style::kDim);
    return;
  }
  const auto visible = static_cast<std::size_t>(rows);
  std::size_t first = 0;
  if (model.selected_index() >= visible) first = model.selected_index() + 1 - visible;
  const bool more = queue.size() > first + visible;
  for (std::size_t i = first; i < queue.size() && i < first + visible; ++i) {
    const RequestView& request = queue[i];
    const bool selected = i == model.selected_index() && model.focus() == Focus::kQueue;
    std::string line = std::string(i == model.selected_index() ? "> " : "  ") +
                       pad(request_name(request.robot_id, request.request_id), 10) +
                       pad(point_name(request.point), 10) + pad(request.mode, 5) +
                       pad(core::describe(request.point, request.proposal), 9) +
                       pad(match_short(request), 26) + time_left(request.deadline_ns, now_ns);
    if (width >= 120) line = pad(line, 76) + request.reason;
    const bool last_row = i + 1 == first + visible;
    const int room = width - (more && last_row ? 10 : 0);
    canvas.text(top + 1 + static_cast<int>(i - first), 0, pad(line, static_cast<std::size_t>(room)),
                selected ? Style::kSelected : Style::kNormal);
  }
  if (more) {
    canvas.text(top + rows, width - 9,
                "+" + std::to_string(queue.size() - first - visible) + " more", Style::kDim);
  }
}

std::string tau_line(const RequestView& request) {
  const std::string tau = fixed(request.tau, 2);
  if (!request.match) return "stored match: none (tau " + tau + ")";
  const auto& m = *request.match;
  const bool above = m.similarity > request.tau;
  return "match #" + std::to_string(m.correction_id) + " " +
         core::describe(request.point, m.choice) + ": similarity " + fixed(m.similarity, 2) +
         (above ? " > " : " <= ") + "tau " + tau + ", " +
         (request.would_reuse ? "the robot would reuse it"
                              : (above ? "not reused" : "too far, not reused"));
}

// The slot cursor, long ("cursor slot 11 (b) 3.4 m, Enter revises") or short ("cursor
// 11 (b) 3.4 m, ...") for 80 columns.
std::string cursor_text(const StationModel& model, const RequestView& request, bool longer) {
  const int cursor = model.slot_cursor();
  if (cursor < 0) return "keys: a approve, s shoot, d dribble";
  std::string out = std::string(longer ? "cursor slot " : "cursor ") + std::to_string(cursor);
  if (cursor >= 10) out += " (" + std::string(1, static_cast<char>('a' + cursor - 10)) + ")";
  if (static_cast<std::size_t>(cursor) < request.state.slot_dist.size()) {
    out += " " + fixed(request.state.slot_dist[static_cast<std::size_t>(cursor)], 1) + " m";
  }
  return out +
         (cursor == request.proposal.slot ? " = proposal, Enter approves" : ", Enter revises");
}

struct TextLine {
  std::string text;
  Style style = Style::kNormal;
};

// The request's text under its pictures, every line whole (wrapped, never cut): the
// proposal and why, the tau line, the goal and the cursor, the slot distances.
std::vector<TextLine> request_text(const StationModel& model, const RequestView& request,
                                   int width) {
  std::vector<TextLine> out;
  const auto add = [&](const std::string& text, Style style) {
    for (auto& line : wrap(text, width)) out.push_back(TextLine{std::move(line), style});
  };
  add("proposal: " + core::describe(request.point, request.proposal) +
          " - why: " + (request.reason.empty() ? "(the robot did not say)" : request.reason),
      Style::kProposal);
  if (const auto repeat = model.answered_before(request)) {
    add("you answered " + core::describe(request.point, repeat->choice) + " here before (#" +
            std::to_string(repeat->correction_id) + ", similarity " + fixed(repeat->similarity, 2) +
            " > tau " + fixed(request.tau, 2) + ")",
        Style::kWarning);
  }
  add(tau_line(request), Style::kNormal);
  const bool behind = core::goal_behind(request.state.goal_angle);
  const std::string goal = "goal " + std::to_string(degrees(request.state.goal_angle)) + "deg " +
                           fixed(request.state.goal_dist, 1) + " m" + (behind ? " (behind)" : "");
  std::string goal_line = goal + " | " + cursor_text(model, request, true);
  if (static_cast<int>(goal_line.size()) > width) {
    goal_line = goal + " | " + cursor_text(model, request, false);
  }
  add(goal_line, Style::kNormal);
  std::string slots = "slots " + std::to_string(request.state.slot_dist.size() - 1) + "..0 now " +
                      slot_digits(request.state);
  if (request.match) {
    if (const CorrectionView* stored = model.correction(request.match->correction_id)) {
      slots += "  match #" + std::to_string(stored->id) + " " + slot_digits(stored->state);
    }
  }
  add(slots + " (m)", Style::kDim);
  return out;
}

// "R robot, heading 17deg  o ball ...": the longest legend that fits.
std::string field_legend(const RobotView* robot, int width) {
  if (robot == nullptr) return "R robot o ball D obstacle * proposal";
  const std::string heading = "heading " + std::to_string(degrees(robot->pose_heading)) + "deg";
  for (const std::string& legend :
       {"R robot, " + heading + "  o ball  D obstacle  * proposal",
        "R robot " + heading + "  o ball  D obstacle", "R robot " + heading + " o ball D obstacle",
        "R " + heading + "  o ball  D obstacle", "R " + heading}) {
    if (static_cast<int>(legend.size()) <= width) return legend;
  }
  return "R " + heading;
}

void draw_request(Canvas& canvas, const StationModel& model, int top, int rows, int width,
                  std::uint64_t now_ns, double max_range_m) {
  const RequestView* request = model.selected();
  if (request == nullptr) {
    header(canvas, top, 0, width, "Request");
    canvas.text(top + 1, 1, "waiting for a decision request", Style::kDim);
    return;
  }
  header(canvas, top, 0, width,
         "Request " + request_name(request->robot_id, request->request_id) + ": " +
             std::string(core::to_string(request->point)) + ", mode " + request->mode);
  // The time left at the right of the header, red in the last ten seconds.
  const std::string left = " " + time_left(request->deadline_ns, now_ns) + " ";
  canvas.text(top, width - 2 - static_cast<int>(left.size()), left,
              request->deadline_ns < now_ns + 10'000'000'000ULL ? Style::kWarning : Style::kHeader);
  auto text = request_text(model, *request, width - 2);
  const int text_rows =
      std::min(static_cast<int>(text.size()), std::max(0, rows - 1 - kMinPictureRows));
  // Not enough room: the reason's later lines (it is in the queue too from 120 columns)
  // give way first, then the last lines.
  while (static_cast<int>(text.size()) > text_rows && text.size() > 1 &&
         text[1].style == Style::kProposal) {
    text.erase(text.begin() + 1);
  }
  text.resize(static_cast<std::size_t>(text_rows));
  const int picture_rows = rows - 1 - text_rows;
  const int fan_width = std::min(width / 2, 5 + 5 * static_cast<int>(model.slot_count()));
  draw_fan(canvas, top + 1, 0, fan_width, picture_rows, *request, model.slot_cursor(), max_range_m);
  const auto robot = model.robots().find(request->robot_id);
  const RobotView* seen = robot == model.robots().end() ? nullptr : &robot->second;
  const int field_left = fan_width + 1;
  canvas.text(top + 1, field_left, field_legend(seen, width - field_left - 1), Style::kDim);
  draw_field(canvas, top + 2, field_left, width - field_left, picture_rows - 1, *request, seen,
             model.slot_cursor(), max_range_m);
  for (int i = 0; i < text_rows; ++i) {
    const auto& line = text[static_cast<std::size_t>(i)];
    canvas.text(top + 1 + picture_rows + i, 1, line.text, line.style);
  }
}

std::string history_line(const HistoryEntry& entry) {
  const auto& c = entry.correction;
  std::string state = c.live ? "live" : "retracted";
  if (!c.live && entry.redone_as != 0) state = "redone as #" + std::to_string(entry.redone_as);
  if (entry.undo_pending) state = "retracting";
  if (entry.redo_pending) state = "redoing";
  return pad("#" + std::to_string(c.id), 7) + pad("R" + std::to_string(c.author_robot), 5) +
         pad(std::string(c.point == core::DecisionPoint::kAction ? "action" : "direction"), 10) +
         pad(core::describe(c.point, c.choice), 9) + state;
}

void draw_history(Canvas& canvas, const StationModel& model, int top, int left, int rows,
                  int width) {
  const auto& history = model.history();
  const bool focused = model.focus() == Focus::kHistory;
  header(canvas, top, left, width,
         "History (" + std::to_string(history.size()) + ")" +
             (focused ? ": x retract, r redo" : ": h to browse"));
  if (history.empty()) {
    canvas.text(top + 1, left + 1, "no correction of " + model.teacher_id() + " yet", Style::kDim);
    return;
  }
  const int list_rows = std::max(1, rows - 3);
  const std::size_t cursor = std::min(model.history_cursor(), history.size() - 1);
  std::size_t first = 0;
  if (cursor >= static_cast<std::size_t>(list_rows)) first = cursor + 1 - list_rows;
  for (std::size_t i = first; i < history.size() && i < first + list_rows; ++i) {
    const bool here = i == cursor;
    canvas.text(
        top + 1 + static_cast<int>(i - first), left,
        pad((here ? "> " : "  ") + history_line(history[i]), static_cast<std::size_t>(width)),
        here && focused ? Style::kSelected
                        : (history[i].correction.live ? Style::kNormal : Style::kDim));
  }
  const auto& c = history[cursor].correction;
  const int detail = top + 1 + list_rows;
  canvas.text(detail, left + 1,
              "#" + std::to_string(c.id) + " goal " + std::to_string(degrees(c.state.goal_angle)) +
                  "deg " + fixed(c.state.goal_dist, 1) + " m, rev " + std::to_string(c.revision),
              Style::kDim);
  canvas.text(detail + 1, left + 1, "slots now " + slot_digits(c.state) + " (m)", Style::kDim);
}

void draw_log(Canvas& canvas, const StationModel& model, int top, int rows, int width) {
  const SessionStats& s = model.stats();
  std::size_t stored = 0;
  for (const auto& entry : model.history()) stored += entry.correction.live ? 1 : 0;
  const std::size_t back = model.log_scroll();
  header(canvas, top, 0, width,
         back > 0 ? "Log, " + std::to_string(back) + " line(s) back: PgDn newer, PgUp older"
                  : "Log | approved " + std::to_string(s.approved) + ", revised " +
                        std::to_string(s.revised) + ", expired " + std::to_string(s.expired) +
                        ", elsewhere " + std::to_string(s.answered_elsewhere) + ", stored " +
                        std::to_string(stored));
  // Newest at the bottom; a long line wraps (a warning is never cut), older lines give way.
  const auto& lines = model.log_lines();
  std::vector<TextLine> shown;
  for (auto it = lines.rbegin() + static_cast<std::ptrdiff_t>(std::min(back, lines.size()));
       it != lines.rend() && static_cast<int>(shown.size()) < rows; ++it) {
    auto parts = wrap(it->text, width - 2);
    for (auto part = parts.rbegin(); part != parts.rend(); ++part) {
      shown.push_back(TextLine{*part, it->warning ? Style::kWarning : Style::kNormal});
    }
  }
  const int count = std::min(rows, static_cast<int>(shown.size()));
  for (int i = 0; i < count; ++i) {
    const auto& line = shown[static_cast<std::size_t>(count - 1 - i)];
    canvas.text(top + 1 + i, 1, line.text, line.style);
  }
}

void draw_box(Canvas& canvas, const std::vector<std::string>& lines, Style style) {
  std::size_t w = 0;
  for (const auto& l : lines) w = std::max(w, l.size());
  const int box_w = std::min(canvas.width() - 2, static_cast<int>(w) + 4);
  const int box_h = std::min(canvas.height() - 2, static_cast<int>(lines.size()) + 2);
  const int top = (canvas.height() - box_h) / 2;
  const int left = (canvas.width() - box_w) / 2;
  for (int r = 0; r < box_h; ++r) {
    const bool edge = r == 0 || r == box_h - 1;
    for (int c = 0; c < box_w; ++c) {
      const bool side = c == 0 || c == box_w - 1;
      canvas.put(top + r, left + c, edge ? '=' : (side ? '|' : ' '), style);
    }
  }
  for (int i = 0; i + 2 < box_h && i < static_cast<int>(lines.size()); ++i) {
    canvas.text(top + 1 + i, left + 2,
                lines[static_cast<std::size_t>(i)].substr(0, static_cast<std::size_t>(box_w - 4)),
                style);
  }
}

// Keys that came at once, held until the next key says what to do with them.
void draw_held_keys(Canvas& canvas, const StationModel& model) {
  const auto& held = model.held_keys();
  if (held.empty()) return;
  const std::size_t count = held.size() + model.held_dropped();
  std::string labels;
  for (const auto& key : held) {
    if (labels.size() + key.label.size() > 48) {
      labels += " ...";
      break;
    }
    labels += (labels.empty() ? "" : " ") + key.label;
  }
  draw_box(canvas,
           {std::to_string(count) + (count == 1 ? " key came" : " keys came") +
                " at once (a paste, or typed ahead):",
            labels, "None was done.  y: do them in order   any other key: drop them"},
           Style::kWarning);
}

// Every robot finished and nothing waits: the session's summary stays up until q (the
// launcher used to close the station 0.2 s after the last robot, outcome unseen).
bool all_finished(const StationModel& model) {
  if (model.robots().empty() || !model.queue().empty()) return false;
  for (const auto& [id, robot] : model.robots()) {
    if (!StationModel::finished(robot)) return false;
  }
  return true;
}

void draw_summary(Canvas& canvas, const StationModel& model) {
  std::vector<std::string> lines{
      "All " + std::to_string(model.robots().size()) + " robot(s) finished their trials.", ""};
  std::size_t shown = 0;
  for (const auto& [id, robot] : model.robots()) {
    if (++shown > 6) {
      lines.push_back("+" + std::to_string(model.robots().size() - 6) + " more");
      break;
    }
    lines.push_back(pad("R" + std::to_string(id), 5) +
                    trial_summary(model.trials(id), robot).substr(0, 56));
  }
  const SessionStats& s = model.stats();
  std::size_t stored = 0;
  for (const auto& entry : model.history()) stored += entry.correction.live ? 1 : 0;
  lines.push_back("");
  lines.push_back("You approved " + std::to_string(s.approved) + ", revised " +
                  std::to_string(s.revised) + ", let " + std::to_string(s.expired) + " expire; " +
                  std::to_string(stored) + " correction(s) stored.");
  lines.push_back("q closes the station.");
  draw_box(canvas, lines, Style::kTitle);
}

void draw_quitting(Canvas& canvas, const StationModel& model, std::uint64_t now_ns) {
  const auto operations = model.store_operations();
  std::string waiting;
  for (const auto& op : operations) waiting += (waiting.empty() ? "" : ", ") + op;
  const double left = model.quitting_deadline_ns() > now_ns
                          ? static_cast<double>(model.quitting_deadline_ns() - now_ns) * 1e-9
                          : 0.0;
  std::vector<std::string> lines{"Quitting: waiting for the store to answer", waiting.substr(0, 56),
                                 "at most " + fixed(left, 1) + " s more; Ctrl-C quits now"};
  draw_box(canvas, lines, Style::kWarning);
}

void draw_help_line(Canvas& canvas, const StationModel& model, int row) {
  canvas.fill_row(row, ' ', Style::kTitle);
  if (model.quit_asked()) {
    canvas.text(row, 0,
                " " + std::to_string(model.queue().size()) +
                    " pending! quit anyway? q or y: quit, any other key: stay",
                Style::kWarning);
    return;
  }
  if (model.focus() == Focus::kHistory) {
    canvas.text(row, 0, " HISTORY: up/down browse  x retract  r redo  h/Esc back  ? help  q quit",
                Style::kTitle);
    return;
  }
  canvas.text(row, 0,
              canvas.width() >= 120
                  ? " a approve  s/d revise to shoot/dribble  <-/-> slot, Enter revise to it  "
                    "Tab/up/down select  h history  u undo  ? help  q quit"
                  : kHelpLine,
              Style::kTitle);
}

}  // namespace

const std::vector<std::string>& help_lines() {
  static const std::vector<std::string> lines{
      "Keys (any key closes this)",
      "a          approve the robot's proposal (nothing is stored)",
      "s / d      revise the action to shoot / dribble (the proposal: approve)",
      "<- / ->    move the slot cursor ^ among the offered slots",
      "Enter      revise the dribble direction to the slot under the cursor",
      "Tab down j next request        Shift-Tab up k  previous request",
      "u          undo: retract your newest live correction",
      "h          your corrections (history); h or Esc: back to the queue",
      "  up/down  browse    x  retract it    r  redo a retracted one",
      "PgUp/PgDn  older / newer log lines     ?  this help",
      "q          quit (asks first while requests are pending; waits for",
      "           the store to answer your undo and redo)",
      "Keys that come at once (a paste) are held: y does them, any other",
      "key drops them.",
      "Fan: a bar per slot, its height the free space, the robot's left on",
      "the left; # obstacle, G goal slot, P proposal, ^ cursor, a-e = 10-14.",
      "Field: R robot, o ball, D obstacle seen, G goal, * proposal, + cursor.",
      "tau: a stored correction more similar than tau is reused by the robot.",
  };
  return lines;
}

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

Canvas render(const StationModel& model, int width, int height, std::uint64_t now_ns,
              double max_range_m) {
  Canvas canvas(std::max(width, 0), std::max(height, 0));
  if (width < kMinWidth || height < kMinHeight) {
    canvas.text(0, 0, "terminal too small:");
    canvas.text(1, 0,
                "need " + std::to_string(kMinWidth) + "x" + std::to_string(kMinHeight) + ", have " +
                    std::to_string(width) + "x" + std::to_string(height));
    canvas.text(2, 0, "keys do nothing");
    canvas.text(3, 0, "until it grows;");
    canvas.text(4, 0, std::to_string(model.queue().size()) + " pending;");
    canvas.text(5, 0, "Ctrl-C quits");
    return canvas;
  }
  draw_title(canvas, model);
  const int extra = height - kMinHeight;
  const int robots = static_cast<int>(std::max<std::size_t>(1, model.robots().size()));
  const int robot_rows = std::min(robots, 2 + extra / 5);
  const int queued = static_cast<int>(std::max<std::size_t>(2, model.queue().size()));
  const int queue_rows = std::min(queued, 2 + extra / 5);
  const int log_rows = 2 + extra / 4;
  int row = 1;
  draw_robots(canvas, model, row, robot_rows, width);
  row += robot_rows + 1;
  draw_queue(canvas, model, row, queue_rows, width, now_ns);
  row += queue_rows + 1;
  const int help_row = height - 1;
  const int log_top = help_row - log_rows - 1;
  const int middle_rows = log_top - row;
  const bool side_history = width >= 130;
  const int request_width = side_history ? width - kHistoryPaneWidth - 1 : width;
  if (model.history_shown() && !side_history) {
    draw_history(canvas, model, row, 0, middle_rows, width);
  } else {
    draw_request(canvas, model, row, middle_rows, request_width, now_ns, max_range_m);
  }
  if (side_history) {
    draw_history(canvas, model, row, request_width + 1, middle_rows, kHistoryPaneWidth);
  }
  draw_log(canvas, model, log_top, log_rows, width);
  draw_help_line(canvas, model, help_row);
  if (model.help_open()) draw_box(canvas, help_lines(), Style::kTitle);
  if (model.quit_asked()) {
    draw_box(canvas,
             {std::to_string(model.queue().size()) + " request(s) pending: robots wait for you.",
              "Quit anyway?  q or y: quit   any other key: stay"},
             Style::kWarning);
  }
  if (all_finished(model) && !model.help_open() && !model.history_shown()) {
    draw_summary(canvas, model);
  }
  draw_held_keys(canvas, model);
  if (model.quitting()) draw_quitting(canvas, model, now_ns);
  return canvas;
}

}  // namespace cdemo::station
