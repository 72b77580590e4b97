#pragma once

#include <atomic>
#include <chrono>

namespace cdemo::util {

// Turns SIGINT and SIGTERM into a flag, and into a file descriptor that becomes
// readable, so that event loops blocked in poll() wake at once instead of checking the
// flag on a timer; a second signal while stopping exits at once. One per process,
// installed from main().
class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  [[nodiscard]] static bool requested();
  // The signal number that asked us to stop, 0 if none.
  [[nodiscard]] static int signal_number();
  // Sleeps up to `timeout`, returning early (true) when a stop was requested.
  static bool wait_for(std::chrono::milliseconds timeout);
  // Lets code other than a signal (a test, a fatal error) request the stop.
  static void request();
  // Readable once a stop was requested (for poll()), -1 while no StopSignal is
  // installed. Never read it: it stays readable.
  [[nodiscard]] static int wake_fd();
};

}  // namespace cdemo::util
