#include "process/spawn.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::process {
namespace {

namespace fs = std::filesystem;

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return exit_code_of(status);
}

TEST(Spawn, SendsBothStreamsToALogDescriptor) {
  const fs::path log = fs::temp_directory_path() / ("qvsim_spawn_log_" + std::to_string(::getpid()));
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  const Spawned child =
      spawn(SpawnSpec{.program = "/bin/sh", .args = {"-c", "echo out; echo err >&2"}, .capture = false, .log_fd = fd});
  ::close(fd);
  EXPECT_EQ(child.out_fd, -1);
  EXPECT_EQ(wait_exit(child.pid), 0);
  std::ostringstream text;
  text << std::ifstream(log).rdbuf();
  EXPECT_EQ(text.str(), "out\nerr\n");
  fs::remove(log);
}

TEST(Spawn, SetsTheTimerSlackItIsGiven) {
  const Spawned child = spawn(SpawnSpec{.program = "/bin/sh",
                                        .args = {"-c", "cat /proc/self/timerslack_ns"},
                                        .timer_slack_ns = 1000});
  std::string out(64, '\0');
  const ssize_t n = ::read(child.out_fd, out.data(), out.size());
  ::close(child.out_fd);
  ::close(child.err_fd);
  EXPECT_EQ(wait_exit(child.pid), 0);
  ASSERT_GT(n, 0);
  EXPECT_EQ(out.substr(0, static_cast<std::size_t>(n)), "1000\n");
}

TEST(Spawn, RefusedSchedulingIsAnErrorNamingIt) {
  try {  // priorities end at 99: refused for root too
    spawn(SpawnSpec{.program = "/bin/true", .fifo_priority = 1000});
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot run /bin/true under SCHED_FIFO: ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace qvsim::process
