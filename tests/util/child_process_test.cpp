// util::ChildProcess: a launcher killed by SIGKILL leaves no child behind, and a child
// inherits no descriptor but stdin, stdout and stderr.
#include "cdemo/util/child_process.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <sstream>
#include <string>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;

// Gone, or a zombie waiting for whoever inherited it.
bool dead(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  if (!stat) return true;
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  return close == std::string::npos || close + 2 >= text.size() || text[close + 2] == 'Z' ||
         text[close + 2] == 'X';
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ChildProcess, AChildDiesWithItsLauncherAndInheritsNoDescriptor) {
  test::TempDir dir;
  const std::string child_log = dir.file("child");
  test::ChildProcess launcher(test::binary("tests/util/child_process_launcher"), {child_log},
                              dir.file("launcher"));
  int child = 0;
  ASSERT_TRUE(test::wait_until(
      [&] {
        child = std::atoi(launcher.stdout_text().c_str());
        return child > 0 && read_file(child_log + ".out").find('2') != std::string::npos;
      },
      10s))
      << launcher.stderr_text();
  std::istringstream fds(read_file(child_log + ".out"));
  std::string fd;
  std::string seen;
  while (fds >> fd) seen += fd + " ";
  EXPECT_EQ(seen, "0 1 2 ") << "the child inherited more than stdin, stdout and stderr";

  EXPECT_EQ(launcher.stop(SIGKILL, 5s), 128 + SIGKILL);
  const bool died = test::wait_until([&] { return dead(child); }, 5s);
  if (!died) kill(child, SIGKILL);  // leave nothing behind, even when failing
  EXPECT_TRUE(died) << "child " << child << " outlived its SIGKILLed launcher";
}

}  // namespace
}  // namespace cdemo
