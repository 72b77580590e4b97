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

// The first of four DDS domain ids of this test process's own, in [20, 219] (it may use
// the next three too), so that tests running in parallel do not cross. Stable within
// one process: claimed once with claim_domain_block().
[[nodiscard]] int unique_domain_id();

// Claims a block of four domain ids that no other holder has (an flock on
// /tmp/cdemo_test_domains_<block>.lock, held until this process ends) and returns its
// first id. Each call claims another block; throws when all 50 are held.
[[nodiscard]] int claim_domain_block();

// Polls `condition` every 5 ms until it holds or `timeout` passes.
bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout);

// Processes whose command line mentions `needle` (this test process excluded).
int processes_mentioning(const std::string& needle);

// Child processes that are always stopped and reaped (see cdemo/util/child_process.hpp).
using ChildProcess = util::ChildProcess;

// Path of a program built in this tree, e.g. binary("robot_agent/robot_agent"), or in
// $CDEMO_TEST_PROGRAMS_DIR when that is set.
[[nodiscard]] std::string binary(const std::string& relative);
[[nodiscard]] std::string source_path(const std::string& relative);

}  // namespace cdemo::test
