#include "cdemo/util/wait.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <ctime>
#include <stdexcept>
#include <system_error>

namespace cdemo::util {

unsigned wait_readable(std::initializer_list<int> fds,
                       std::optional<std::chrono::nanoseconds> timeout) {
  constexpr std::size_t kMax = 8;
  if (fds.size() > kMax) throw std::invalid_argument("wait_readable: more than 8 fds");
  std::array<pollfd, kMax> polled{};
  std::size_t n = 0;
  for (const int fd : fds) polled[n++] = pollfd{fd, POLLIN, 0};  // poll ignores fd < 0
  timespec ts{};
  if (timeout) {
    const auto ns = std::max<std::chrono::nanoseconds::rep>(timeout->count(), 0);
    ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  }
  // ppoll for a nanosecond timeout: poll()'s milliseconds would wake a loop up to 1 ms
  // early, and it would spin until its deadline.
  const int ready = ppoll(polled.data(), n, timeout ? &ts : nullptr, nullptr);
  if (ready < 0) {
    if (errno == EINTR) return 0;
    throw std::system_error(errno, std::generic_category(), "poll");
  }
  unsigned mask = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if ((polled[i].revents & (POLLIN | POLLHUP | POLLERR)) != 0) mask |= 1U << i;
  }
  return mask;
}

Wakeup::Wakeup() : fd_(eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
  if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "eventfd");
}

Wakeup::~Wakeup() { close(fd_); }

void Wakeup::notify() {
  const std::uint64_t one = 1;
  (void)!write(fd_, &one, sizeof one);  // fails only when the counter is full: still set
}

void Wakeup::clear() {
  std::uint64_t count = 0;
  (void)!read(fd_, &count, sizeof count);  // EAGAIN when it was clear already
}

}  // namespace cdemo::util
