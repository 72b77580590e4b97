#include "cdemo/util/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace cdemo::util {

std::string format_minutes(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-:--";
  const auto total = static_cast<long>(std::lround(seconds));
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%ld:%02ld", total / 60, total % 60);
  return buffer;
}

Progress::Progress(std::string stage, std::size_t total, bool enabled)
    : stage_(std::move(stage)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t steps) {
  done_ += steps;
  draw(false);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  if (tty_ || drawn_ != done_) draw(true);
  if (tty_) std::fputc('\n', stderr);
}

void Progress::draw(bool force) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const auto since_draw = now - last_draw_;
  const auto min_gap = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000);
  if (!force && since_draw < min_gap && done_ < total_) return;
  last_draw_ = now;
  drawn_ = done_;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double fraction = total_ == 0 ? 1.0 : static_cast<double>(done_) / total_;
  const double left = done_ == 0 ? NAN : elapsed * (1.0 - fraction) / fraction;
  std::fprintf(stderr, "%s%s: %zu/%zu (%3.0f%%) elapsed %s, left %s%s", tty_ ? "\r\033[K" : "",
               stage_.c_str(), done_, total_, 100.0 * fraction, format_minutes(elapsed).c_str(),
               format_minutes(left).c_str(), tty_ ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace cdemo::util
