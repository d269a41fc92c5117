#include "messages/fault_command.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

FaultCommand good(FaultKind kind, double magnitude) {
  FaultCommand f;
  f.header = {1, 0, 0.0, 1'767'225'600'000'000'000, "operator"};
  f.fault_id = 5;
  f.target = "sensors";
  f.topic = "qvsim/measurement/gyro";
  f.kind = kind;
  f.magnitude = magnitude;
  return f;
}

TEST(FaultCommand, AcceptsEachKindInItsRange) {
  EXPECT_TRUE(validate(good(FaultKind::clear, 0.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::drop, 1.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::duplicate, 0.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::reorder, 0.5)).ok());
  EXPECT_TRUE(validate(good(FaultKind::delay, 0.25)).ok());
  EXPECT_TRUE(validate(good(FaultKind::delay, kMaxFaultDelay_s)).ok());
  EXPECT_TRUE(validate(good(FaultKind::kill, 2.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::pause, -3.0)).ok());  // magnitude unused
  EXPECT_TRUE(validate(good(FaultKind::loss, 0.3)).ok());
  EXPECT_TRUE(validate(good(FaultKind::partition, 0.0)).ok());
  FaultCommand every = good(FaultKind::pause, 0.0);
  every.target = std::string("*");  // (assigning the literal trips GCC 12's -Wrestrict bug 105329)
  every.topic.clear();              // the service itself
  EXPECT_TRUE(validate(every).ok());
}

TEST(FaultCommand, RejectsEachDefectWithItsReasonAndField) {
  FaultCommand f = good(FaultKind::drop, 0.5);
  f.header.seq = 0;
  EXPECT_EQ(validate(f).reason, Reason::bad_header);

  f = good(static_cast<FaultKind>(9), 0.5);
  EXPECT_EQ(validate(f).reason, Reason::unknown_code);

  f = good(FaultKind::drop, 0.5);
  f.target.clear();
  EXPECT_EQ(validate(f).reason, Reason::bad_text);
  EXPECT_EQ(validate(f).field, "target");

  f = good(FaultKind::drop, 0.5);
  f.topic = std::string(kMaxTopicChars + 1, 't');
  EXPECT_EQ(validate(f).field, "topic");

  f = good(FaultKind::delay, 0.2);
  f.topic.clear();  // a topic fault must say which topic
  EXPECT_EQ(validate(f).reason, Reason::bad_text);
  EXPECT_EQ(validate(f).field, "topic");

  EXPECT_EQ(validate(good(FaultKind::drop, 1.01)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::duplicate, -0.1)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::reorder, 1.5)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::loss, 1.5)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::delay, -1.0)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::delay, kMaxFaultDelay_s * 1.01)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::kill, -1.0)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::pause, std::nan(""))).reason, Reason::non_finite);
  EXPECT_EQ(validate(good(FaultKind::delay, INFINITY)).reason, Reason::non_finite);
}

}  // namespace
}  // namespace qvsim::messages
