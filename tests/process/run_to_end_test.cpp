#include "process/run_to_end.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::process {
namespace {

Finished sh(const std::string& script) { return run_to_end(Tool{.program = "/bin/sh", .args = {"-c", script}}); }

TEST(RunToEnd, CapturesStdoutAndStderrApartWithTheExitCode) {
  const Finished f = sh("echo out; echo err >&2; echo more; exit 3");
  EXPECT_EQ(f.exit_code, 3);
  EXPECT_EQ(f.out, "out\nmore\n");
  EXPECT_EQ(f.err, "err\n");
}

TEST(RunToEnd, ASignalGives128PlusItsNumber) { EXPECT_EQ(sh("kill -TERM $$").exit_code, 128 + 15); }

TEST(RunToEnd, FindsANameOnPathOnlyWhenAsked) {
  EXPECT_EQ(run_to_end(Tool{.program = "sh", .args = {"-c", "echo hi"}, .search_path = true}).out, "hi\n");
  EXPECT_THROW(run_to_end(Tool{.program = "sh", .args = {"-c", "true"}}), std::runtime_error);  // not a path
}

TEST(RunToEnd, AProgramThatCannotRunIsAnErrorWithTheReason) {
  try {
    run_to_end(Tool{.program = "/nonexistent/tool"});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot run /nonexistent/tool: No such file or directory");
  }
}

// Both pipes are read together: a child that fills its stderr pipe before it closes stdout
// would block forever if they were read one after the other.
TEST(RunToEnd, MuchOutputOnBothStreamsDoesNotBlock) {
  const Finished f = sh("head -c 300000 /dev/zero >&2; head -c 200000 /dev/zero");
  EXPECT_EQ(f.exit_code, 0);
  EXPECT_EQ(f.err.size(), 300'000u);
  EXPECT_EQ(f.out.size(), 200'000u);
}

TEST(RunToEnd, TheChildReadsDevNullAndInheritsNoDescriptor) {
  // A descriptor without O_CLOEXEC, as a DDS socket may be: the tool must not hold it.
  const int fd = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(fd, 3);
  const Finished f = sh("readlink /proc/self/fd/0; ls /proc/$$/fd");
  ::close(fd);
  EXPECT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(f.out, "/dev/null\n0\n1\n2\n");
}

TEST(RunToEnd, InheritedOutputIsNotCaptured) {
  const Finished f = run_to_end(Tool{.program = "/bin/sh", .args = {"-c", "exit 4"}, .output = Output::inherit});
  EXPECT_EQ(f.exit_code, 4);
  EXPECT_TRUE(f.out.empty());
}

}  // namespace
}  // namespace qvsim::process
