#include "cdemo/util/signals.hpp"

#include <unistd.h>

#include <condition_variable>
#include <csignal>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace cdemo::util {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<bool> g_installed{false};

extern "C" void on_stop_signal(int signal) {
  if (g_stop.exchange(true)) {
    // Second signal: the user insists. _exit is async-signal-safe.
    _exit(128 + signal);
  }
  g_signal.store(signal);
}

}  // namespace

StopSignal::StopSignal() {
  if (g_installed.exchange(true)) throw std::logic_error("StopSignal: only one per process");
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

StopSignal::~StopSignal() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  g_installed.store(false);
}

bool StopSignal::requested() { return g_stop.load(); }
int StopSignal::signal_number() { return g_signal.load(); }
void StopSignal::request() { g_stop.store(true); }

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
