#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>

namespace cdemo::util {

// A one-line progress display on stderr: stage, count, rate and time left. It draws
// in place on a terminal and prints a plain line every few seconds otherwise.
class Progress {
 public:
  Progress(std::string stage, std::size_t total, bool enabled = true);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t steps = 1);
  void finish();

 private:
  void draw(bool force);

  std::string stage_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::size_t drawn_ = static_cast<std::size_t>(-1);
  bool enabled_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

// "m:ss", the form of Table I.
[[nodiscard]] std::string format_minutes(double seconds);

}  // namespace cdemo::util
