#include "cdemo/util/signals.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <csignal>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace cdemo::util {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<bool> g_installed{false};
// The self-pipe: a byte written on the first stop wakes every poll() on its read end.
// write() is async-signal-safe, and the pipe is non-blocking so that it never blocks.
std::atomic<int> g_pipe_read{-1};
std::atomic<int> g_pipe_write{-1};

void wake_pollers() {
  const int fd = g_pipe_write.load();
  if (fd >= 0) {
    const char byte = 1;
    (void)!write(fd, &byte, 1);
  }
}

extern "C" void on_stop_signal(int signal) {
  if (g_stop.exchange(true)) {
    // Second signal: the user insists. _exit is async-signal-safe.
    _exit(128 + signal);
  }
  // write() may set errno; the interrupted code may be about to read it (issue 26).
  const int saved_errno = errno;
  g_signal.store(signal);
  wake_pollers();
  errno = saved_errno;
}

}  // namespace

StopSignal::StopSignal() {
  if (g_installed.exchange(true)) throw std::logic_error("StopSignal: only one per process");
  int fds[2] = {-1, -1};
  if (pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    g_installed.store(false);
    throw std::runtime_error("StopSignal: pipe2 failed");
  }
  g_pipe_read.store(fds[0]);
  g_pipe_write.store(fds[1]);
  if (g_stop.load()) wake_pollers();  // requested before we were installed
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM}) {
    if (sigaction(signal, &action, nullptr) != 0) {
      const std::string why = std::strerror(errno);
      close(fds[0]);
      close(fds[1]);
      g_pipe_read.store(-1);
      g_pipe_write.store(-1);
      g_installed.store(false);
      throw std::runtime_error("StopSignal: sigaction failed: " + why);
    }
  }
}

StopSignal::~StopSignal() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const int read_end = g_pipe_read.exchange(-1);
  const int write_end = g_pipe_write.exchange(-1);
  if (read_end >= 0) close(read_end);
  if (write_end >= 0) close(write_end);
  g_installed.store(false);
}

bool StopSignal::requested() { return g_stop.load(); }
int StopSignal::signal_number() { return g_signal.load(); }
void StopSignal::request() {
  if (!g_stop.exchange(true)) wake_pollers();
}
int StopSignal::wake_fd() { return g_pipe_read.load(); }

bool StopSignal::wait_for(std::chrono::milliseconds timeout) {
  // Polling keeps this async-signal-safe; 5 ms granularity is plenty for shutdown.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!g_stop.load()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        deadline - now, std::chrono::milliseconds(5)));
  }
  return true;
}

}  // namespace cdemo::util
