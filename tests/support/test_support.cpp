#include "support/test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace cdemo::test {

namespace fs = std::filesystem;

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  const fs::path base = fs::path(CDEMO_BINARY_DIR) / "test-tmp";
  fs::create_directories(base);
  path_ = base / ("t" + std::to_string(getpid()) + "_" + std::to_string(counter++));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

namespace {

// Robots keep a default outbox in $XDG_STATE_HOME/cdemo when given no --outbox or
// --cache (issue 26); a test's robots get a folder of this test process's own, so that
// what one test leaves pending is never delivered into another test's store.
struct PrivateStateHome {
  PrivateStateHome()
      : path(fs::path(CDEMO_BINARY_DIR) / "test-tmp" / ("state" + std::to_string(getpid()))) {
    std::error_code ec;
    fs::create_directories(path, ec);
    ::setenv("XDG_STATE_HOME", path.c_str(), 1);
    ::unsetenv("STATE_DIRECTORY");
  }
  ~PrivateStateHome() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  PrivateStateHome(const PrivateStateHome&) = delete;
  PrivateStateHome& operator=(const PrivateStateHome&) = delete;
  fs::path path;
};
const PrivateStateHome private_state_home;

// Test processes that run at once (ctest -j) must not share a DDS domain: with
// 20 + pid % 200 two of them could, and Sizes/StationInTmux once saw another test's store
// on its domain. Each process claims a block of kDomainsPerBlock ids (tests use the first
// and up to two more) by an flock on a file in /tmp, shared by every build tree of the
// machine; the lock is the open descriptor's, so it is released when the process ends,
// however it ends.
constexpr int kFirstDomain = 20;
constexpr int kDomainsPerBlock = 4;
constexpr int kDomainBlocks = 50;  // domains 20..219

}  // namespace

int claim_domain_block() {
  const int start = static_cast<int>(getpid() % kDomainBlocks);
  for (int i = 0; i < kDomainBlocks; ++i) {
    const int block = (start + i) % kDomainBlocks;
    const std::string path = "/tmp/cdemo_test_domains_" + std::to_string(block) + ".lock";
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) return kFirstDomain + kDomainsPerBlock * block;
    close(fd);
  }
  throw std::runtime_error("no free block of DDS domains: all " + std::to_string(kDomainBlocks) +
                           " are held by running tests (/tmp/cdemo_test_domains_*.lock)");
}

int unique_domain_id() {
  static const int domain = claim_domain_block();  // the descriptor stays open: held
  return domain;
}

int processes_mentioning(const std::string& needle) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const auto name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stoi(name) == getpid()) continue;
    // A process may end while it is read: its cmdline then fails to read (ESRCH, which
    // the stream reports by throwing), and an ended process mentions nothing.
    std::string cmdline;
    try {
      std::ifstream in(entry.path() / "cmdline");
      cmdline.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    } catch (const std::exception&) {
      continue;
    }
    for (auto& c : cmdline) {
      if (c == '\0') c = ' ';
    }
    if (cmdline.find(needle) != std::string::npos) ++count;
  }
  return count;
}

bool wait_until(const std::function<bool()>& condition, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

std::string binary(const std::string& relative) {
  // CDEMO_TEST_PROGRAMS_DIR: run a test against the programs of another build tree (a
  // build of main, to see a new test fail there before its fix).
  if (const char* other = std::getenv("CDEMO_TEST_PROGRAMS_DIR"); other != nullptr && *other != 0) {
    return (fs::path(other) / relative).string();
  }
  return (fs::path(CDEMO_BINARY_DIR) / relative).string();
}

std::string source_path(const std::string& relative) {
  return (fs::path(CDEMO_SOURCE_DIR) / relative).string();
}

}  // namespace cdemo::test
