#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cdemo::test {

// A fresh folder under the build tree, removed when the object goes.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A DDS domain id of this test process's own, in [20, 219], so that tests running in
// parallel do not cross. Stable within one process.
[[nodiscard]] int unique_domain_id();

// Polls `condition` every 5 ms until it holds or `timeout` passes.
bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

// A child process with stdout and stderr sent to files; killed (SIGTERM, then
// SIGKILL) and reaped in the destructor so that no test leaves a process behind.
class ChildProcess {
 public:
  ChildProcess(const std::string& program, const std::vector<std::string>& args,
               const std::string& log_prefix);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  [[nodiscard]] int pid() const { return pid_; }
  [[nodiscard]] bool running();
  // Sends `signal` and waits up to `timeout` for the exit; returns the exit status
  // as from waitpid's WEXITSTATUS, 128+signal if killed, or -1 on timeout.
  int stop(int signal, std::chrono::milliseconds timeout);
  // Waits for a normal exit up to `timeout`; -1 on timeout.
  int wait(std::chrono::milliseconds timeout);
  [[nodiscard]] std::string stdout_text() const;
  [[nodiscard]] std::string stderr_text() const;

 private:
  int pid_ = -1;
  int status_ = -1;
  bool reaped_ = false;
  std::string out_path_;
  std::string err_path_;
};

// Path of a program built in this tree, e.g. binary("robot_agent/robot_agent").
[[nodiscard]] std::string binary(const std::string& relative);
[[nodiscard]] std::string source_path(const std::string& relative);

}  // namespace cdemo::test
