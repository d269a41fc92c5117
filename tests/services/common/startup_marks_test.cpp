// The start-up marks: CLOCK_MONOTONIC (the clock every process of a host shares: the same as
// std::chrono::steady_clock on Linux), the first instant kept, one mark per matched peer.
#include "common/startup_marks.hpp"

#include <chrono>

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

TEST(StartupMarks, AreOnTheSteadyClock) {
  const double before = steady_s();
  const double mark = monotonic_s();
  const double after = steady_s();
  EXPECT_LE(before, mark);
  EXPECT_LE(mark, after);
}

TEST(StartupMarks, AMarkKeepsItsFirstInstant) {
  StartupMarks marks;
  mark_once(marks, "run");
  const double first = marks.at("run");
  marks["other"] = 0.0;
  mark_once(marks, "run");
  mark_once(marks, "other");
  EXPECT_EQ(marks.at("run"), first);
  EXPECT_EQ(marks.at("other"), 0.0);
}

TEST(StartupMarks, EachMatchedPeerOnceUpToTheWantedCount) {
  StartupMarks marks;
  mark_matched(marks, "state readers", 0, 3);
  EXPECT_TRUE(marks.empty());
  mark_matched(marks, "state readers", 2, 3);  // two at once
  ASSERT_EQ(marks.size(), 2U);
  const double second = marks.at("state readers 2/3");
  mark_matched(marks, "state readers", 5, 3);  // more than wanted: only up to 3/3
  EXPECT_EQ(marks.size(), 3U);
  EXPECT_EQ(marks.at("state readers 2/3"), second);
  EXPECT_TRUE(marks.contains("state readers 3/3"));
  EXPECT_FALSE(marks.contains("state readers 4/3"));
}

}  // namespace
}  // namespace qvsim::services
