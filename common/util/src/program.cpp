#include "cdemo/util/program.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <stdexcept>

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
  namespace fs = std::filesystem;
  const auto refuse = [&](const std::string& why) {
    throw std::invalid_argument(flag + ": " + path + ": " + why);
  };
  std::error_code ec;
  if (fs::is_directory(path, ec)) refuse("is a directory");
  if (fs::exists(path, ec)) {
    if (::access(path.c_str(), W_OK) != 0)
      refuse(std::string("cannot write: ") + std::strerror(errno));
    return;
  }
  fs::path folder = fs::path(path).parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::is_directory(folder, ec)) refuse("folder " + folder.string() + " does not exist");
  if (::access(folder.c_str(), W_OK) != 0) {
    refuse("cannot write in " + folder.string() + ": " + std::strerror(errno));
  }
}

}  // namespace cdemo::util
