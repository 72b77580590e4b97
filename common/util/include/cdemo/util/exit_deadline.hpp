#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace cdemo::util {

// Bounds how long a shutdown may take. Made when a program starts stopping; if it
// is still alive `budget` later, it logs the phase the shutdown was stuck in and
// ends the process with _exit(exit_code). Only for programs whose state is safe
// at any instant (the store commits before it replies, so an _exit loses nothing
// acknowledged): there the worst a stuck library teardown can do is keep the
// process up, and a service that ignores SIGTERM is worse than one that exits
// without tidying up. Fast DDS 2.9 can deadlock while tearing down after a flood
// (docs/store.md, "Shutdown").
class ExitDeadline {
 public:
  ExitDeadline(std::chrono::milliseconds budget, int exit_code, std::string program);
  ~ExitDeadline();  // the shutdown finished in time: disarms
  ExitDeadline(const ExitDeadline&) = delete;
  ExitDeadline& operator=(const ExitDeadline&) = delete;

  // Names what the shutdown does now, for the message if it gets stuck there.
  void phase(const char* what);

 private:
  void watch(std::chrono::milliseconds budget);

  int exit_code_;
  std::string program_;
  std::atomic<const char*> phase_{"stopping"};
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace cdemo::util
