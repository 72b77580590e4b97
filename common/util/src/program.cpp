#include "cdemo/util/program.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "cdemo/util/output_file.hpp"
#include "cdemo/util/signals.hpp"

namespace cdemo::util {

int run_program(const std::function<void()>& validate, const std::function<int()>& run) {
  try {
    validate();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  StopSignal stop;
  try {
    return run();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

void check_writable(const std::string& flag, const std::string& path) {
  if (path.empty()) return;
  const auto refuse = [&](const std::string& why) {
    throw std::invalid_argument(flag + ": " + why);
  };
  auto target = resolve_output(path);
  if (!target) refuse(target.error().message);
  const std::string& file = target.value().path;
  if (target.value().write_through || std::filesystem::exists(file)) {
    if (::access(file.c_str(), W_OK) != 0) {
      refuse(path + ": cannot write: " + std::strerror(errno));
    }
    if (target.value().write_through) {
      // A FIFO must have its reader now: the run would end writing into nothing.
      const int fd = ::open(file.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
      if (fd < 0 && errno == ENXIO) refuse(path + ": a FIFO that no process reads");
      if (fd >= 0) ::close(fd);
      return;
    }
  }
  // Replaced through a temporary file beside it: its folder must be writable.
  std::filesystem::path folder = std::filesystem::path(file).parent_path();
  if (folder.empty()) folder = ".";
  if (::access(folder.c_str(), W_OK) != 0) {
    refuse(path + ": cannot write in " + folder.string() + ": " + std::strerror(errno));
  }
}

}  // namespace cdemo::util
