// The DDS domains that test processes claim: no two holders share a block, and a block
// is free again once its holder has ended.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <set>

#include "support/test_support.hpp"

namespace cdemo {
namespace {

TEST(TestDomains, EveryClaimGetsABlockNoOtherHolderHas) {
  std::set<int> firsts;
  for (int i = 0; i < 5; ++i) {
    const int first = test::claim_domain_block();
    EXPECT_GE(first, 20);
    EXPECT_LE(first + 3, 219);
    EXPECT_EQ((first - 20) % 4, 0) << first;
    firsts.insert(first);
  }
  EXPECT_EQ(firsts.size(), 5U);  // each overlaps none of the others
  EXPECT_EQ(firsts.count(test::unique_domain_id()), 0U);
}

TEST(TestDomains, AnotherProcessDoesNotGetAHeldBlockAndTheBlockIsFreedWhenItsHolderEnds) {
  const int mine = test::unique_domain_id();
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Another process: it inherits no lock of this one's (flock is per open file, and the
    // claims are taken afresh), so it must skip the block held here.
    int claimed = -1;
    try {
      claimed = test::claim_domain_block();
    } catch (...) {
    }
    (void)!write(pipe_fds[1], &claimed, sizeof claimed);
    _exit(0);
  }
  close(pipe_fds[1]);
  int theirs = -1;
  ASSERT_EQ(read(pipe_fds[0], &theirs, sizeof theirs), static_cast<ssize_t>(sizeof theirs));
  close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_NE(theirs, -1);
  EXPECT_NE(theirs, mine);
  // The child has ended, so the block it held is free: claiming until it comes back
  // proves it (at most all 50 blocks).
  bool freed = false;
  for (int i = 0; i < 50 && !freed; ++i) {
    try {
      freed = test::claim_domain_block() == theirs;
    } catch (...) {
      break;
    }
  }
  EXPECT_TRUE(freed) << "block at " << theirs << " still held after its holder ended";
}

}  // namespace
}  // namespace cdemo
