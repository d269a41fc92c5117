#include "launch/service_runner.hpp"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

namespace qvsim::launch {
namespace {

using namespace std::chrono_literals;

TEST(ThreadRunner, GivesTheBodysExitCodeAndTakesNoSignal) {
  ThreadRunner failed([](std::stop_token) { return 1; });
  EXPECT_EQ(failed.finish(1s), 1);
  EXPECT_EQ(failed.poll(), std::optional<int>(1));
  EXPECT_FALSE(failed.signal(SIGKILL));
  EXPECT_FALSE(failed.pid());
}

TEST(ThreadRunner, AStopRequestReachesTheBody) {
  ThreadRunner waiting([](std::stop_token stop) {
    while (!stop.stop_requested()) {
      std::this_thread::sleep_for(1ms);
    }
    return 0;
  });
  EXPECT_FALSE(waiting.poll());
  waiting.request_stop();
  EXPECT_EQ(waiting.finish(1s), 0);
}

TEST(ProcessRunner, StopsWithSigintAndWakesAPausedProcessFirst) {
  ProcessRunner runner(std::make_unique<process::ChildProcess>("t", "/bin/sh", std::vector<std::string>{"-c", "exec sleep 30"}));
  ASSERT_TRUE(runner.pid());
  EXPECT_TRUE(runner.signal(SIGSTOP));
  runner.request_stop();  // SIGCONT, then SIGINT: a stopped process would not act on SIGINT
  EXPECT_EQ(runner.finish(5s), 128 + SIGINT);
}

}  // namespace
}  // namespace qvsim::launch
