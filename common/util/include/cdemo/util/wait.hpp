#pragma once

#include <chrono>
#include <initializer_list>
#include <optional>

namespace cdemo::util {

// Blocks until one of `fds` is readable or `timeout` passes (nullopt: no timeout), so
// that event loops sleep until something happens instead of waking on a timer. Negative
// fds are skipped. Returns a bit per fd, in order (bit 0 for the first): the readable
// ones; 0 when the timeout passed. EINTR counts as a wake-up with nothing readable.
// Throws std::system_error for any other poll() failure.
[[nodiscard]] unsigned wait_readable(std::initializer_list<int> fds,
                                     std::optional<std::chrono::nanoseconds> timeout);

// An eventfd that one thread sets and a poll()ing loop sees: readable from notify()
// until clear(). Throws std::system_error when the kernel gives none.
class Wakeup {
 public:
  Wakeup();
  ~Wakeup();
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  void notify();
  void clear();
  [[nodiscard]] int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

}  // namespace cdemo::util
