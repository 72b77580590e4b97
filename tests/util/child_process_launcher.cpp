// Test helper: opens a descriptor without O_CLOEXEC (as third-party code may), starts
// `sh -c 'ls /proc/$$/fd; exec sleep 60'` with util::ChildProcess, prints the child's
// pid and waits to be killed. child_process_test checks that the child saw only
// stdin, stdout and stderr, and that it dies with the launcher.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "cdemo/util/child_process.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: child_process_launcher LOG_PREFIX\n");
    return 2;
  }
  const int leaky = open("/dev/null", O_RDONLY);  // no O_CLOEXEC, on purpose
  if (leaky < 0) return 3;
  cdemo::util::ChildProcess child("/bin/sh", {"-c", "ls /proc/$$/fd; exec sleep 60"}, argv[1]);
  std::printf("%d\n", child.pid());
  std::fflush(stdout);
  for (;;) pause();
}
