#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "cdemo/util/child_process.hpp"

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

// Processes whose command line mentions `needle` (this test process excluded).
int processes_mentioning(const std::string& needle);

// Child processes that are always stopped and reaped (see cdemo/util/child_process.hpp).
using ChildProcess = util::ChildProcess;

// Path of a program built in this tree, e.g. binary("robot_agent/robot_agent").
[[nodiscard]] std::string binary(const std::string& relative);
[[nodiscard]] std::string source_path(const std::string& relative);

}  // namespace cdemo::test
