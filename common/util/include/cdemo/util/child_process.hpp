#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace cdemo::util {

// A child process with stdout and stderr sent to files (or inherited, for a program
// that needs the terminal). Stopped (SIGTERM, then SIGKILL) and reaped in the
// destructor, so that no process outlives its owner.
class ChildProcess {
 public:
  struct Options {
    bool inherit_terminal = false;         // keep our stdin/stdout/stderr (e.g. an ncurses UI)
    std::vector<std::string> environment;  // extra "KEY=VALUE" entries
  };

  // Throws std::runtime_error when the process cannot be started. `log_prefix`.out and
  // `log_prefix`.err receive its output unless the terminal is inherited.
  ChildProcess(const std::string& program, const std::vector<std::string>& args,
               const std::string& log_prefix);
  ChildProcess(const std::string& program, const std::vector<std::string>& args,
               const std::string& log_prefix, const Options& options);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] int pid() const { return pid_; }
  [[nodiscard]] bool running();
  // Sends `signal` and waits up to `timeout`; returns the exit status (WEXITSTATUS),
  // 128 + signal if killed by one, or -1 on timeout.
  int stop(int signal, std::chrono::milliseconds timeout);
  // Stops politely, then by force: SIGTERM, `grace`, SIGKILL.
  int terminate(std::chrono::milliseconds grace);
  // Waits for an exit up to `timeout`; -1 on timeout.
  int wait(std::chrono::milliseconds timeout);
  [[nodiscard]] std::string stdout_text() const;
  [[nodiscard]] std::string stderr_text() const;

 private:
  int exit_status() const;

  int pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
  std::string out_path_;
  std::string err_path_;
};

}  // namespace cdemo::util
