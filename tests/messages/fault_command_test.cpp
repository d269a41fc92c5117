#include "messages/fault_command.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

/// A valid command of `kind`: the topic a topic fault or clear names, the peer of a loss, and the
/// one number the kind reads set to `value`.
FaultCommand good(FaultKind kind, double value = 0.0) {
  FaultCommand f;
  f.header = {1, 0, 0.0, 1'767'225'600'000'000'000, "operator"};
  f.fault_id = 5;
  f.target = "sensors";
  f.kind = kind;
  switch (kind) {
    case FaultKind::drop:
    case FaultKind::duplicate:
    case FaultKind::reorder:
      f.topic = "qvsim/measurement/gyro";
      f.probability = value;
      break;
    case FaultKind::delay:
      f.topic = "qvsim/measurement/gyro";
      f.delay_s = value;
      break;
    case FaultKind::clear: f.topic = "qvsim/measurement/gyro"; break;
    case FaultKind::loss:
      f.peer = "estimator";
      f.probability = value;
      break;
    case FaultKind::kill: f.restart_after_s = value; break;
    case FaultKind::pause:
    case FaultKind::partition: break;
  }
  return f;
}

TEST(FaultCommand, AcceptsEachKindInItsRange) {
  EXPECT_TRUE(validate(good(FaultKind::clear)).ok());
  EXPECT_TRUE(validate(good(FaultKind::drop, 1.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::duplicate, 0.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::reorder, 0.5)).ok());
  EXPECT_TRUE(validate(good(FaultKind::delay, 0.25)).ok());
  EXPECT_TRUE(validate(good(FaultKind::delay, kMaxFaultDelay_s)).ok());
  EXPECT_TRUE(validate(good(FaultKind::kill, 2.0)).ok());
  EXPECT_TRUE(validate(good(FaultKind::kill, 0.0)).ok());  // the restart policy decides
  EXPECT_TRUE(validate(good(FaultKind::pause)).ok());
  EXPECT_TRUE(validate(good(FaultKind::loss, 0.3)).ok());
  EXPECT_TRUE(validate(good(FaultKind::partition)).ok());
  FaultCommand every = good(FaultKind::clear);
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

  f = good(FaultKind::loss, 0.5);
  f.peer = std::string(kMaxTargetChars + 1, 'p');
  EXPECT_EQ(validate(f).field, "peer");

  f = good(FaultKind::delay, 0.2);
  f.topic.clear();  // a topic fault must say which topic
  EXPECT_EQ(validate(f).reason, Reason::bad_text);
  EXPECT_EQ(validate(f).field, "topic");

  f = good(FaultKind::loss, 0.2);
  f.peer.clear();  // a loss must say between which services
  EXPECT_EQ(validate(f).reason, Reason::bad_text);
  EXPECT_EQ(validate(f).field, "peer");

  EXPECT_EQ(validate(good(FaultKind::drop, 1.01)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::duplicate, -0.1)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::reorder, 1.5)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::loss, 1.5)).field, "probability");
  EXPECT_EQ(validate(good(FaultKind::delay, -1.0)).reason, Reason::out_of_range);
  EXPECT_EQ(validate(good(FaultKind::delay, kMaxFaultDelay_s * 1.01)).field, "delay_s");
  EXPECT_EQ(validate(good(FaultKind::kill, -1.0)).field, "restart_after_s");
  EXPECT_EQ(validate(good(FaultKind::delay, INFINITY)).reason, Reason::non_finite);
  EXPECT_EQ(validate(good(FaultKind::kill, std::nan(""))).reason, Reason::non_finite);
}

// One meaning per field: a field the kind does not read is refused unless it is 0 or "", so a
// sender that put a loss's peer in `topic` or a delay on a kill hears about it.
TEST(FaultCommand, RefusesAFieldItsKindDoesNotRead) {
  FaultCommand f = good(FaultKind::kill, 2.0);
  f.probability = 0.5;
  EXPECT_EQ(validate(f).reason, Reason::out_of_range);
  EXPECT_EQ(validate(f).field, "probability");

  f = good(FaultKind::drop, 0.5);
  f.delay_s = 0.1;
  EXPECT_EQ(validate(f).field, "delay_s");

  f = good(FaultKind::delay, 0.1);
  f.restart_after_s = 1.0;
  EXPECT_EQ(validate(f).field, "restart_after_s");

  f = good(FaultKind::pause);
  f.delay_s = std::nan("");  // unread, and still not finite
  EXPECT_EQ(validate(f).reason, Reason::non_finite);

  f = good(FaultKind::loss, 0.3);
  f.topic = "estimator";  // the old wire layout's place for the peer
  EXPECT_EQ(validate(f).reason, Reason::bad_text);
  EXPECT_EQ(validate(f).field, "topic");

  f = good(FaultKind::drop, 0.3);
  f.peer = "estimator";
  EXPECT_EQ(validate(f).field, "peer");

  f = good(FaultKind::kill, 1.0);
  f.topic = "qvsim/state";
  EXPECT_EQ(validate(f).field, "topic");
}

}  // namespace
}  // namespace qvsim::messages
