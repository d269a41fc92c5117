// SequenceTracker: exact loss accounting from header.seq, case by case.
#include <gtest/gtest.h>

#include "recorder/sequence_tracker.hpp"

namespace qvsim::services {
namespace {

using Arrival = SequenceTracker::Arrival;

TEST(SequenceTracker, InOrderLosesNothing) {
  SequenceTracker t;
  EXPECT_EQ(t.observe(1), Arrival::first);
  for (std::uint64_t s = 2; s <= 100; ++s) {
    EXPECT_EQ(t.observe(s), Arrival::in_order);
  }
  EXPECT_EQ(t.received(), 100u);
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.before_start(), 0u);
}

TEST(SequenceTracker, GapsCountEveryMissingSeq) {
  SequenceTracker t;
  for (std::uint64_t s : {1, 2, 3, 7, 8, 20}) {  // missing 4-6 and 9-19
    t.observe(s);
  }
  EXPECT_EQ(t.lost(), 3u + 11u);
  EXPECT_EQ(t.received(), 6u);
}

TEST(SequenceTracker, LateArrivalsAreNoLongerLost) {
  SequenceTracker t;
  for (std::uint64_t s : {1, 2, 6}) {
    t.observe(s);
  }
  EXPECT_EQ(t.lost(), 3u);
  EXPECT_EQ(t.observe(4), Arrival::late);  // splits the gap 3-5
  EXPECT_EQ(t.observe(3), Arrival::late);
  EXPECT_EQ(t.observe(5), Arrival::late);
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.late(), 3u);
  EXPECT_EQ(t.observe(4), Arrival::duplicate);  // the gap is gone now
  EXPECT_EQ(t.duplicates(), 1u);
  EXPECT_EQ(t.received(), 6u);
}

TEST(SequenceTracker, DuplicatesAreNotCountedTwice) {
  SequenceTracker t;
  t.observe(1);
  t.observe(2);
  EXPECT_EQ(t.observe(2), Arrival::duplicate);
  EXPECT_EQ(t.received(), 2u);
  EXPECT_EQ(t.duplicates(), 1u);
}

TEST(SequenceTracker, ARestartedWriterBeginsANewIncarnation) {
  SequenceTracker t;
  for (std::uint64_t s : {1, 2, 3, 5}) {  // 4 lost, then the writer is killed and restarted
    t.observe(s);
  }
  EXPECT_EQ(t.observe(1), Arrival::restart);
  EXPECT_EQ(t.observe(2), Arrival::in_order);
  EXPECT_EQ(t.observe(4), Arrival::gap);  // 3 of the new incarnation lost
  EXPECT_EQ(t.restarts(), 1u);
  EXPECT_EQ(t.lost(), 2u);
  EXPECT_EQ(t.received(), 7u);
}

TEST(SequenceTracker, ALateJoinerCountsWhatItMissedSeparately) {
  SequenceTracker t;
  t.observe(41);
  t.observe(42);
  EXPECT_EQ(t.before_start(), 40u);
  EXPECT_EQ(t.lost(), 0u);
}

TEST(SequenceTracker, GapMemoryIsBounded) {
  SequenceTracker t;
  std::uint64_t s = 1;
  for (std::size_t i = 0; i < SequenceTracker::kMaxGapRanges + 10; ++i) {
    t.observe(s);
    s += 2;  // every other seq missing: one gap range per sample
  }
  EXPECT_EQ(t.lost(), SequenceTracker::kMaxGapRanges + 9);
  EXPECT_EQ(t.observe(2), Arrival::duplicate);  // its gap was given up (documented)
  EXPECT_EQ(t.observe(s - 3), Arrival::late);   // a recent gap is still known
}

}  // namespace
}  // namespace qvsim::services
