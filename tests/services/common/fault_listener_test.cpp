// A service's end of qvsim/fault (common/fault_listener.hpp) on the in-process bus: commands for
// this service set the shim of its bus, others (another service, a topic it does not publish,
// the launcher's kinds) do not; invalid ones are rejected and counted; every step is announced
// as an Event; the seed depends on scenario seed, service and topic.
#include "common/fault_listener.hpp"

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "service_test_support.hpp"

namespace qvsim::services {
namespace {

using namespace std::chrono_literals;
using bus::TopicId;
using messages::FaultKind;

/// `value`: the delay of a delay, the probability of the other topic faults (0 for the rest).
messages::FaultCommand command(std::string target, std::string topic, FaultKind kind, double value,
                               std::uint64_t id) {
  messages::FaultCommand c;
  c.fault_id = id;
  c.target = std::move(target);
  c.topic = std::move(topic);
  c.kind = kind;
  (kind == FaultKind::delay ? c.delay_s : c.probability) = value;
  c.header.sim_time_s = 0.0;
  return c;
}

/// Polls until `done` holds or a second passes.
template <class F>
bool eventually(F done) {
  for (int i = 0; i < 100 && !done(); ++i) {
    std::this_thread::sleep_for(10ms);
  }
  return done();
}

TEST(FaultListener, AppliesWhatIsAddressedToItsServiceOnlyAndAnnouncesIt) {
  const core::SimScenario scenario = testing::small_scenario(1.0);
  const bus::Bus sensors_bus = testing::make_bus(186, "sensors", false);
  const bus::Bus operator_bus = testing::make_bus(186, "operator", false);
  testing::Recorder<messages::Event> events(operator_bus);
  FaultListener listener(scenario, sensors_bus, testing::quiet_logger("sensors"));
  auto out = operator_bus.writer<messages::FaultCommand>();

  ASSERT_TRUE(out.write(command("estimator", "qvsim/estimate", FaultKind::drop, 0.5, 1)));  // not ours
  ASSERT_TRUE(out.write(command("sensors", "qvsim/state", FaultKind::drop, 0.5, 2)));       // not published here
  ASSERT_TRUE(out.write(command("sensors", "", FaultKind::pause, 0.0, 3)));                 // the launcher's
  ASSERT_TRUE(out.write(command("*", "qvsim/measurement/vector", FaultKind::delay, 0.2, 4)));
  ASSERT_FALSE(out.write(command("sensors", "qvsim/measurement/vector", FaultKind::drop, 2.0, 5)));  // refused by validation
  messages::FaultCommand bad = command("sensors", "qvsim/measurement/vector", FaultKind::drop, 2.0, 6);
  bad.header.seq = 9;
  bad.header.source = "operator";
  ASSERT_TRUE(out.write_raw(bad));  // past the writer's check: the reader must reject it

  ASSERT_TRUE(eventually([&] { return sensors_bus.faults().engaged(TopicId::vector_measurement); }));
  const auto set = sensors_bus.faults().faults(TopicId::vector_measurement);
  ASSERT_EQ(set.size(), 1u);
  const bus::TopicFault* f = &set[0];
  EXPECT_EQ(f->kind, FaultKind::delay);
  EXPECT_EQ(f->fault_id, 4u);
  EXPECT_EQ(f->seed, fault_seed(scenario.seed, "sensors", "qvsim/measurement/vector"));
  EXPECT_FALSE(sensors_bus.faults().engaged(TopicId::state));
  EXPECT_FALSE(sensors_bus.faults().engaged(TopicId::estimate));

  ASSERT_TRUE(eventually([&] { return events.samples().size() >= 2; }));
  const auto e = events.samples();
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].code, static_cast<std::uint32_t>(messages::EventCode::shim_refused));
  EXPECT_EQ(e[1].code, static_cast<std::uint32_t>(messages::EventCode::shim_armed));
  EXPECT_EQ(e[1].header.source, "sensors/faults");
  EXPECT_EQ(e[1].kind, messages::EventKind::info) << "not a symptom for the launcher's detection";

  ASSERT_TRUE(out.write(command("sensors", "", FaultKind::clear, 0.0, 0)));
  ASSERT_TRUE(eventually([&] { return !sensors_bus.faults().engaged(TopicId::vector_measurement); }));
  ASSERT_TRUE(eventually([&] { return events.samples().size() >= 3; }));
  EXPECT_EQ(events.samples()[2].code, static_cast<std::uint32_t>(messages::EventCode::shim_ended));

  const std::string summary = core::write_fields(listener.summary()).dump();
  EXPECT_NE(summary.find("\"rejected_total\":1"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"applied\":2"), std::string::npos) << summary;  // the delay and the clear
  EXPECT_NE(summary.find("\"refused\":1"), std::string::npos) << summary;
}

TEST(FaultListener, SeedsDifferByServiceTopicAndScenario) {
  const std::uint64_t a = fault_seed(42, "sensors", "qvsim/measurement/vector");
  EXPECT_EQ(a, fault_seed(42, "sensors", "qvsim/measurement/vector"));
  EXPECT_NE(a, fault_seed(43, "sensors", "qvsim/measurement/vector"));
  EXPECT_NE(a, fault_seed(42, "controller", "qvsim/measurement/vector"));
  EXPECT_NE(a, fault_seed(42, "sensors", "qvsim/measurement/gyro"));
}

}  // namespace
}  // namespace qvsim::services
