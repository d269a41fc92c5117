#include "process/child_process.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>

#include <gtest/gtest.h>

namespace qvsim::process {
namespace {

using namespace std::chrono_literals;

TEST(ChildProcess, GivesTheExitCodeAndRunsInItsOwnProcessGroup) {
  ChildProcess child("t", "/bin/sh", {"-c", "echo a line; sleep 0.2; exit 5"});
  EXPECT_EQ(::getpgid(child.pid()), child.pid());  // a terminal's Ctrl-C reaches only the launcher
  EXPECT_FALSE(child.poll());
  EXPECT_EQ(child.wait_for(5s), 5);
  EXPECT_EQ(child.poll(), std::optional<int>(5));
}

TEST(ChildProcess, IsKilledWhenTheBoundPasses) {
  // exec: a grandchild would hold the output pipes open, and wait_for joins their reader.
  ChildProcess child("t", "/bin/sh", {"-c", "exec sleep 30"});
  EXPECT_EQ(child.wait_for(100ms), 128 + SIGKILL);
}

TEST(ChildProcess, ASignalReachesIt) {
  ChildProcess child("t", "/bin/sh", {"-c", "exec sleep 30"});
  child.signal(SIGTERM);
  EXPECT_EQ(child.wait_for(5s), 128 + SIGTERM);
}

TEST(ChildProcess, GivesTheCpuTimeItUsedOnceReapedAndNoneBefore) {
  // A busy shell loop, then a sleep: its CPU time is the loop's, less than its wall time.
  ChildProcess child("t", "/bin/sh", {"-c", "i=0; while [ $i -lt 100000 ]; do i=$((i+1)); done; sleep 0.3"});
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(child.cpu_s().has_value());
  EXPECT_EQ(child.wait_for(30s), 0);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(child.cpu_s().has_value());
  EXPECT_GT(*child.cpu_s(), 0.005);
  EXPECT_LT(*child.cpu_s(), wall_s - 0.2);  // the 0.3 s sleep is wall time, not CPU
}

TEST(ChildProcess, AProgramThatCannotRunIsAnError) {
  EXPECT_THROW(ChildProcess("t", "/nonexistent/service", {}), std::runtime_error);
}

}  // namespace
}  // namespace qvsim::process
