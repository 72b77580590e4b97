#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace cdemo::util {

// A child process with stdout and stderr sent to files (or inherited, for a program
// that needs the terminal). Stopped (SIGTERM, then SIGKILL) and reaped in the
// destructor, so that no process outlives its owner. If the owner dies without a
// destructor (SIGKILL, a crash), the child gets SIGTERM (PR_SET_PDEATHSIG): Linux
// sends it when the *thread* that started the child ends, so start children from a
// thread that lives as long as they should. The child inherits no file descriptor but
// stdin, stdout and stderr.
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
  // In the child after fork: only async-signal-safe calls. Never returns.
  [[noreturn]] void start_child(const std::string& program, std::vector<char*>& argv,
                                std::vector<char*>& envp, const Options& options, pid_t parent);
  static void close_descriptors_from(int lowest);

  int pid_ = -1;
  int status_ = 0;
  bool reaped_ = false;
  std::string out_path_;
  std::string err_path_;
};

}  // namespace cdemo::util
