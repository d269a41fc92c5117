#include "messages/event.hpp"

#include <string>

#include <gtest/gtest.h>

namespace qvsim::messages {
namespace {

Event good() {
  Event e;
  e.header = {2, 100, 10.0, 1'767'225'600'000'000'000, "estimator"};
  e.kind = EventKind::error;
  e.severity = Severity::error;
  e.code = 7;
  e.text = "covariance lost positive definiteness";
  return e;
}

TEST(Event, AcceptsEventsOfEveryKind) {
  for (std::uint32_t k = 0; k <= static_cast<std::uint32_t>(EventKind::resumed); ++k) {
    Event e = good();
    e.kind = static_cast<EventKind>(k);
    e.new_mode = ServiceMode::running;  // so a mode change changes the mode
    EXPECT_TRUE(validate(e).ok()) << k;
  }
  Event longest = good();
  longest.text = std::string(kMaxEventTextChars, 'x');
  EXPECT_TRUE(validate(longest).ok());
}

TEST(Event, RejectsEachDefectWithItsReasonAndField) {
  Event e = good();
  e.header.wall_time_ns = -1;
  EXPECT_EQ(validate(e).reason, Reason::bad_timestamp);

  e = good();
  e.kind = static_cast<EventKind>(5);
  EXPECT_EQ(validate(e).reason, Reason::unknown_code);
  EXPECT_EQ(validate(e).field, "kind");

  e = good();
  e.severity = static_cast<Severity>(4);
  EXPECT_EQ(validate(e).field, "severity");

  e = good();
  e.old_mode = static_cast<ServiceMode>(99);
  EXPECT_EQ(validate(e).reason, Reason::unknown_code);
  EXPECT_EQ(validate(e).field, "old_mode");

  e = good();
  e.new_mode = static_cast<ServiceMode>(99);
  EXPECT_EQ(validate(e).field, "new_mode");

  e = good();
  e.text.clear();
  EXPECT_EQ(validate(e).reason, Reason::bad_text);

  e = good();
  e.text = std::string(kMaxEventTextChars + 1, 'x');
  EXPECT_EQ(validate(e).reason, Reason::bad_text);

  e = good();
  e.text = "escape \x1b[31m";
  EXPECT_EQ(validate(e).reason, Reason::bad_text);

  e = good();
  e.kind = EventKind::mode_change;
  e.old_mode = e.new_mode = ServiceMode::safe;
  EXPECT_EQ(validate(e).reason, Reason::inconsistent);
}

}  // namespace
}  // namespace qvsim::messages
