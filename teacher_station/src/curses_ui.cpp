#include "curses_ui.hpp"

#include <curses.h>
#include <spdlog/spdlog.h>
#include <term.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstring>
#include <iostream>
#include <type_traits>

#include "cdemo/dds/convert.hpp"
#include "cdemo/station/screen.hpp"
#include "cdemo/util/signals.hpp"
#include "cdemo/util/wait.hpp"
#include "event_apply.hpp"

namespace cdemo::station_app {
namespace {

volatile std::sig_atomic_t g_curses_active = 0;

// Bracketed paste (xterm, and most terminals since): a paste comes between these two
// sequences, so that it can be told from typing; a terminal without it ignores them.
constexpr const char* kBracketedPasteOn = "\033[?2004h";
constexpr const char* kBracketedPasteOff = "\033[?2004l";
constexpr int kPasteStart = KEY_MAX + 1;
constexpr int kPasteEnd = KEY_MAX + 2;
// A key this soon after keys that came together belongs with them (the rest of a paste
// the terminal wrote in pieces); a person's next key takes longer.
constexpr std::uint64_t kTogetherNs = 100'000'000ULL;
// A key that came alone waits this long for company before it acts: a terminal (or a
// loaded machine) may hand the first byte of a paste or burst over in a read of its own,
// and that first key must not act (issue 27: "uuqy" undid once before the rest came).
// A person does not notice 50 ms; two keys typed by hand are farther apart.
constexpr int kSettleMs = 50;
// How long a quit waits for the store to answer the undo and redo it started.
constexpr std::uint64_t kQuitWaitNs = 6'000'000'000ULL;

// What a crash handler needs to give the terminal back, prepared before ncurses
// starts: the terminal modes as they were, and the escape sequences that leave the
// alternate screen, show the cursor and reset attributes. endwin() is not
// async-signal-safe (it allocates and writes through stdio); tcsetattr() and write()
// are.
struct CrashRestore {
  termios modes{};
  bool have_modes = false;
  std::array<char, 256> reset{};
  std::size_t reset_length = 0;
};
CrashRestore g_restore;

void append_reset(const char* sequence) {
  if (sequence == nullptr || sequence == reinterpret_cast<const char*>(-1)) return;
  const std::size_t n = std::strlen(sequence);
  if (g_restore.reset_length + n > g_restore.reset.size()) return;
  std::memcpy(g_restore.reset.data() + g_restore.reset_length, sequence, n);
  g_restore.reset_length += n;
}

void write_to_terminal(const char* sequence) {
  (void)!write(STDOUT_FILENO, sequence, std::strlen(sequence));
}

// Called once ncurses knows the terminal, so that its own strings are used.
void prepare_reset_sequence() {
  g_restore.reset_length = 0;
  append_reset(tigetstr(const_cast<char*>("sgr0")));
  append_reset(tigetstr(const_cast<char*>("cnorm")));
  append_reset(tigetstr(const_cast<char*>("rmkx")));
  append_reset(tigetstr(const_cast<char*>("rmcup")));
  if (g_restore.reset_length == 0) append_reset("\033[0m\033[?25h\033[?1049l");  // ANSI
  append_reset(kBracketedPasteOff);
  append_reset("\r\n");
}

// A crash must not leave the terminal raw and invisible: restore it with
// async-signal-safe calls only, then let the signal do what it would have done.
extern "C" void on_crash_signal(int signal) {
  if (g_curses_active != 0) {
    g_curses_active = 0;
    if (g_restore.reset_length > 0) {
      (void)!write(STDOUT_FILENO, g_restore.reset.data(), g_restore.reset_length);
    }
    if (g_restore.have_modes) (void)tcsetattr(STDIN_FILENO, TCSANOW, &g_restore.modes);
  }
  // SA_RESETHAND has put the default action back; raise it again.
  (void)raise(signal);
}

void install_crash_handlers() {
  g_restore.have_modes = tcgetattr(STDIN_FILENO, &g_restore.modes) == 0;
  for (int signal : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) {
    struct sigaction action {};
    action.sa_handler = on_crash_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(signal, &action, nullptr);
  }
}

enum Pair : short {
  kPairTitle = 1,
  kPairHeader,
  kPairWarning,
  kPairGoal,
  kPairCursor,
  kPairObstacle,
  kPairBall,
  kPairRobot,
  kPairGood,
};

chtype attribute(station::Style style, bool colour) {
  using station::Style;
  auto pair = [&](short p, chtype fallback) { return colour ? COLOR_PAIR(p) : fallback; };
  switch (style) {
    case Style::kNormal:
      return A_NORMAL;
    case Style::kTitle:
      return pair(kPairTitle, A_REVERSE);
    case Style::kHeader:
      return pair(kPairHeader, A_BOLD);
    case Style::kSelected:
      return A_REVERSE;
    case Style::kWarning:
      return pair(kPairWarning, A_BOLD) | A_BOLD;
    case Style::kGoal:
      return pair(kPairGoal, A_BOLD);
    case Style::kCursor:
      return pair(kPairCursor, A_REVERSE) | A_REVERSE;
    case Style::kProposal:
      return A_BOLD;
    case Style::kObstacle:
      return pair(kPairObstacle, A_BOLD);
    case Style::kDim:
      return A_DIM;
    case Style::kBall:
      return pair(kPairBall, A_BOLD) | A_BOLD;
    case Style::kRobot:
      return pair(kPairRobot, A_REVERSE) | A_BOLD;
    case Style::kGood:
      return pair(kPairGood, A_BOLD);
  }
  return A_NORMAL;
}

station::Key map_key(int ch) {
  using station::Key;
  switch (ch) {
    case 'a':
    case 'A':
      return Key::kApprove;
    case 's':
    case 'S':
      return Key::kReviseShoot;
    case 'd':
    case 'D':
      return Key::kReviseDribble;
    case KEY_LEFT:
      return Key::kSlotLeft;
    case KEY_RIGHT:
      return Key::kSlotRight;
    case '\n':
    case '\r':
    case KEY_ENTER:
      return Key::kReviseSlot;
    case '\t':
    case KEY_DOWN:
    case 'j':
      return Key::kNextRequest;
    case KEY_UP:
    case KEY_BTAB:
    case 'k':
      return Key::kPrevRequest;
    case 'u':
    case 'U':
      return Key::kUndo;
    case 'h':
    case 'H':
      return Key::kHistory;
    case 'x':
    case 'X':
    case KEY_DC:
      return Key::kRetract;
    case 'r':
    case 'R':
      return Key::kRedo;
    case '?':
      return Key::kHelp;
    case 'y':
    case 'Y':
      return Key::kYes;
    case 27:  // Esc
      return Key::kCancel;
    case 'q':
    case 'Q':
      return Key::kQuit;
    case KEY_PPAGE:
      return Key::kLogOlder;
    case KEY_NPAGE:
      return Key::kLogNewer;
    default:
      // Not dropped: an unmapped key still closes the help and the quit question, which
      // say "any key".
      return Key::kOther;
  }
}

// What the teacher would call the key, for showing held keys.
std::string key_label(int ch) {
  switch (ch) {
    case ' ':
      return "Space";
    case '\n':
    case '\r':
    case KEY_ENTER:
      return "Enter";
    case '\t':
      return "Tab";
    case 27:
      return "Esc";
    case KEY_LEFT:
      return "<-";
    case KEY_RIGHT:
      return "->";
    case KEY_UP:
      return "up";
    case KEY_DOWN:
      return "down";
    default:
      break;
  }
  if (ch > 32 && ch < 127) return std::string(1, static_cast<char>(ch));
  const char* name = keyname(ch);
  return name != nullptr ? name : "?";
}

// The keys of one wake-up, and whether they came together: several in one read, inside
// a bracketed paste, or within kTogetherNs of keys that came together.
class KeyReader {
 public:
  struct Batch {
    std::vector<station::KeyPress> keys;
    bool together = false;
  };

  Batch read(std::uint64_t now_ns) {
    Batch batch;
    bool pasted = in_paste_;
    for (int ch = getch(); ch != ERR; ch = getch()) {
      if (ch == KEY_RESIZE) continue;  // redrawn on the next pass
      if (ch == kPasteStart) {
        in_paste_ = pasted = true;
      } else if (ch == kPasteEnd) {
        in_paste_ = false;
      } else {
        batch.keys.push_back(station::KeyPress{map_key(ch), key_label(ch)});
      }
    }
    if (batch.keys.empty()) return batch;
    if (batch.keys.size() == 1 && !pasted && now_ns >= last_together_ns_ + kTogetherNs) {
      napms(kSettleMs);
      for (int ch = getch(); ch != ERR; ch = getch()) {
        if (ch == KEY_RESIZE) continue;
        if (ch == kPasteStart || ch == kPasteEnd) {
          in_paste_ = ch == kPasteStart;
          pasted = true;
          continue;
        }
        batch.keys.push_back(station::KeyPress{map_key(ch), key_label(ch)});
      }
    }
    batch.together = pasted || batch.keys.size() > 1 || now_ns < last_together_ns_ + kTogetherNs;
    if (batch.together) last_together_ns_ = now_ns;
    return batch;
  }

 private:
  bool in_paste_ = false;
  std::uint64_t last_together_ns_ = 0;
};

class Terminal {
 public:
  Terminal() {
    install_crash_handlers();
    initscr();
    prepare_reset_sequence();
    g_curses_active = 1;
    cbreak();  // Ctrl-C stays a signal, caught by StopSignal
    noecho();
    nonl();
    keypad(stdscr, TRUE);
    curs_set(0);
    nodelay(stdscr, TRUE);  // the loop waits in poll(); getch only takes what came
    set_escdelay(25);       // Esc closes overlays without a long wait for a sequence
    define_key("\033[200~", kPasteStart);
    define_key("\033[201~", kPasteEnd);
    // Straight to the terminal: putp() goes through stdio's stdout, which nothing flushes.
    write_to_terminal(kBracketedPasteOn);
    colour_ = has_colors();
    if (colour_) {
      start_color();
      use_default_colors();
      init_pair(kPairTitle, COLOR_BLACK, COLOR_CYAN);
      init_pair(kPairHeader, COLOR_CYAN, -1);
      init_pair(kPairWarning, COLOR_RED, -1);
      init_pair(kPairGoal, COLOR_YELLOW, -1);
      init_pair(kPairCursor, COLOR_BLACK, COLOR_GREEN);
      init_pair(kPairObstacle, COLOR_RED, -1);
      init_pair(kPairBall, COLOR_MAGENTA, -1);
      init_pair(kPairRobot, COLOR_BLACK, COLOR_CYAN);
      init_pair(kPairGood, COLOR_GREEN, -1);
    }
    leave_initial_state();
  }
  ~Terminal() {
    if (g_curses_active != 0) {
      g_curses_active = 0;
      endwin();
      write_to_terminal(kBracketedPasteOff);
    }
  }
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  void draw(const station::Canvas& canvas) {
    erase();
    for (int row = 0; row < canvas.height(); ++row) {
      for (int col = 0; col < canvas.width(); ++col) {
        // The bottom-right cell would scroll some terminals; leave it blank.
        if (row == canvas.height() - 1 && col == canvas.width() - 1) continue;
        mvaddch(row, col,
                static_cast<chtype>(static_cast<unsigned char>(canvas.at(row, col))) |
                    attribute(canvas.style_at(row, col), colour_));
      }
    }
    refresh();
  }

 private:
  // ncurses (6.4, and upstream still) flushes its output after every cursor move while
  // the screen is in its initial state (`_nc_mvcur`: "screen has not been initialized,
  // e.g. low-level terminfo programs"), and doupdate only leaves that state when it
  // resumes after endwin(). Left there, one frame of the request pane went out in about
  // 60 write()s, each a system call (7-9 us on this VM) and, over SSH, a packet. One
  // endwin() and refresh() before the first frame resumes the screen the documented
  // way (modes, keypad and cursor are restored by the refresh), and from then on a
  // frame is flushed once, at the end of its refresh.
  static void leave_initial_state() {
    endwin();
    refresh();
  }

  bool colour_ = false;
};

// Hands a command of the model to the link; false for the quit.
bool apply_command(station_link::StationLink& link, station::StationModel& model,
                   const station::Command& command) {
  bool go_on = true;
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, station::Answer>) {
          // From this thread, before the next redraw: a write to the reliable keep-last
          // feedback writer does not block, and the worker's hand-off and the redraw
          // would both sit on the answer's way to the robot.
          if (auto sent = link.send(c); !sent) {
            model.log(sent.error().message, dds::wall_clock_ns(), true);
          }
        } else if constexpr (std::is_same_v<T, station::UndoCommand>) {
          link.undo_async(c.correction_id);
        } else if constexpr (std::is_same_v<T, station::RedoCommand>) {
          link.redo_async(c.correction);
        } else {
          go_on = false;
        }
      },
      command);
  return go_on;
}

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& part : parts) out += (out.empty() ? "" : ", ") + part;
  return out;
}

}  // namespace

int run_curses(station_link::StationLink& link, station::StationModel& model, double max_range_m,
               std::chrono::milliseconds idle_redraw) {
  std::vector<std::string> not_done;
  {
    Terminal terminal;
    KeyReader reader;
    bool quit = false;
    std::uint64_t wakeups = 0;
    std::uint64_t timer_wakeups = 0;
    while (!util::StopSignal::requested()) {
      const std::uint64_t now = dds::wall_clock_ns();
      for (const auto& event : link.drain()) apply_event(model, event, now);
      for (const auto& again : model.take_resends()) link.send_async(again);
      model.update_store(link.store());
      model.expire(now);
      // A quit waits (bounded) for the store to answer the undo and redo it started:
      // "uuq" typed quickly used to quit with the second retract still queued, lost.
      if (quit && (model.store_operations().empty() || now >= model.quitting_deadline_ns())) break;
      int height = 0;
      int width = 0;
      getmaxyx(stdscr, height, width);
      model.set_screen_complete(width >= station::kMinWidth && height >= station::kMinHeight);
      terminal.draw(station::render(model, width, height, now, max_range_m));
      const auto redraw = model.queue().empty() && !quit
                              ? idle_redraw
                              : std::min(idle_redraw, std::chrono::milliseconds(100));
      const unsigned ready =
          util::wait_readable({STDIN_FILENO, link.event_fd(), util::StopSignal::wake_fd()}, redraw);
      ++wakeups;
      if (ready == 0) ++timer_wakeups;
      const std::uint64_t read_at = dds::wall_clock_ns();
      const auto batch = reader.read(read_at);
      for (const auto& command : model.handle_input(batch.keys, batch.together, read_at)) {
        if (!apply_command(link, model, command)) {
          quit = true;
          model.set_quitting(read_at + kQuitWaitNs);
        }
      }
    }
    spdlog::info("screen loop: {} wake-ups, {} of them redraw timeouts", wakeups, timer_wakeups);
    const std::uint64_t now = dds::wall_clock_ns();
    if (quit) {
      model.log("quit with " + std::to_string(model.queue().size()) + " request(s) pending", now,
                !model.queue().empty());
    }
    not_done = model.store_operations();
    if (!not_done.empty()) {
      model.log("quit before the store answered: " + joined(not_done) + " (not known to be done)",
                now, true);
    }
  }
  // On the terminal as well, now that ncurses has given it back.
  if (!not_done.empty()) {
    std::cerr << "teacher_station: quit before the store answered: " << joined(not_done)
              << " (not known to be done; the history shows what is stored)\n";
  }
  return 0;
}

}  // namespace cdemo::station_app
