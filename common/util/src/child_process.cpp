#include "cdemo/util/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace cdemo::util {

ChildProcess::ChildProcess(const std::string& program, const std::vector<std::string>& args,
                           const std::string& log_prefix)
    : ChildProcess(program, args, log_prefix, Options{}) {}

ChildProcess::ChildProcess(const std::string& program, const std::vector<std::string>& args,
                           const std::string& log_prefix, const Options& options)
    : out_path_(log_prefix + ".out"), err_path_(log_prefix + ".err") {
  // Everything the child needs is built before fork: only async-signal-safe calls after.
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
  for (const auto& e : options.environment) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);

  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("cannot start " + program + ": fork failed");
  if (pid_ == 0) start_child(program, argv, envp, options, parent);
}

void ChildProcess::start_child(const std::string& program, std::vector<char*>& argv,
                               std::vector<char*>& envp, const Options& options, pid_t parent) {
  // A launcher that dies, even by SIGKILL, must not leave its children running. The
  // death signal is tied to the thread that forked, hence the ChildProcess contract
  // (see the header). The parent may have died before prctl: then getppid changed.
  if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) _exit(126);
  if (!options.inherit_terminal) {
    const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    const int null_in = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (out >= 0) dup2(out, STDOUT_FILENO);
    if (err >= 0) dup2(err, STDERR_FILENO);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    // Our own terminal signals (Ctrl-C) are for us to relay, not for the children.
    setpgid(0, 0);
  }
  // Only stdin, stdout and stderr go to the child: the launcher's sockets, files and
  // pipes (DDS, SQLite, logs) opened without O_CLOEXEC would otherwise stay open in
  // every child, and in every orphan.
  close_descriptors_from(3);
  execve(program.c_str(), argv.data(), envp.data());
  _exit(127);
}

void ChildProcess::close_descriptors_from(int lowest) {
  if (close_range(static_cast<unsigned>(lowest), ~0U, 0) == 0) return;
  // Kernels before 5.9: close them one by one (close is async-signal-safe).
  rlimit limit{};
  const long highest = getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY
                           ? static_cast<long>(limit.rlim_cur)
                           : 65536L;
  for (long fd = lowest; fd < highest; ++fd) close(static_cast<int>(fd));
}

ChildProcess::~ChildProcess() {
  if (!reaped_ && pid_ > 0) terminate(std::chrono::milliseconds(3000));
}

bool ChildProcess::running() {
  if (reaped_) return false;
  const int r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) reaped_ = true;
  return !reaped_;
}

int ChildProcess::exit_status() const {
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
  return -1;
}

int ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exit_status();
}

int ChildProcess::stop(int signal, std::chrono::milliseconds timeout) {
  if (running()) kill(pid_, signal);
  return wait(timeout);
}

int ChildProcess::terminate(std::chrono::milliseconds grace) {
  const int status = stop(SIGTERM, grace);
  if (status >= 0) return status;
  return stop(SIGKILL, std::chrono::milliseconds(5000));
}

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::string ChildProcess::stdout_text() const { return slurp(out_path_); }
std::string ChildProcess::stderr_text() const { return slurp(err_path_); }

}  // namespace cdemo::util
