// The scenario's `faults:` (core::FaultSpec) beyond kill and pause: the topic faults (delay, drop,
// duplicate, reorder) and the network faults (loss, partition) are read with their keys, and
// every wrong key, type, topic or range is refused at its file:line with the key and a reason;
// the lockstep rules refuse what would stall the barrier. The base is scenarios/faults.yaml's
// spacecraft in real time, written out here so the test does not depend on the shipped file.
#include <string>

#include <gtest/gtest.h>

#include "core/sim_scenario.hpp"
#include "core/yaml_config.hpp"

namespace qvsim::core {
namespace {

const std::string kBase = R"(seed: 42
duration_s: 100
spacecraft:
  inertia_kg_m2: [10, 12, 8]
  wheels:
    x: {axis_B: [1, 0, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    y: {axis_B: [0, 1, 0], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
    z: {axis_B: [0, 0, 1], max_torque_N_m: 0.05, max_momentum_N_m_s: 1.0}
dynamics:
  tick_s: 0.01
  lockstep: false
  real_time_factor: 4
  lockstep_timeout_s: 10
sensors:
  vectors:
    sun: {sensor_id: 1, r_N: [1, 0, 0], sigma: 0.001, period_s: 1}
    mag: {sensor_id: 2, r_N: [0, 1, 0], sigma: 0.003, period_s: 1}
)";

std::string with_faults(const std::string& faults, bool lockstep = false) {
  std::string base = kBase;
  if (lockstep) {
    base.replace(base.find("lockstep: false"), 15, "lockstep: true ");
  }
  return base + "faults:\n" + faults;
}

int line_of(const std::string& yaml, const std::string& text) {
  const std::size_t at = yaml.find(text);
  EXPECT_NE(at, std::string::npos) << text;
  int line = 1;
  for (std::size_t i = 0; i < at && at != std::string::npos; ++i) {
    line += yaml[i] == '\n' ? 1 : 0;
  }
  return line;
}

void expect_refused(const std::string& yaml, const std::string& marker, const std::string& key,
                    const std::string& reason_part) {
  try {
    parse_sim_scenario(yaml, "bad.yaml");
    ADD_FAILURE() << "accepted; expected an error for " << key;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    const std::string place = "bad.yaml:" + std::to_string(line_of(yaml, marker)) + ": key '" + key + "'";
    EXPECT_EQ(msg.rfind(place, 0), 0u) << "message: " << msg << "\nexpected prefix: " << place;
    EXPECT_NE(msg.find(reason_part), std::string::npos) << "message: " << msg << "\nexpected: " << reason_part;
  }
}

TEST(SimScenarioFaults, ReadsEachNewType) {
  const SimScenario s = parse_sim_scenario(
      with_faults("  late: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 10, duration_s: 5, "
                  "delay_s: 0.2}\n"
                  "  lossy: {type: drop, target: controller, topic: qvsim/command, at_s: 20, duration_s: 2.5, "
                  "probability: 0.25}\n"
                  "  twice: {type: duplicate, target: estimator, topic: qvsim/estimate, at_s: 30, duration_s: 1, "
                  "probability: 1}\n"
                  "  swap: {type: reorder, target: dynamics, topic: qvsim/state, at_s: 40, duration_s: 1, "
                  "probability: 0.5}\n"
                  "  wan: {type: loss, target: controller, peer: dynamics, at_s: 50, duration_s: 8, percent: 30}\n"
                  "  cut: {type: partition, target: controller, at_s: 60, duration_s: 10}\n"),
      "good.yaml");
  ASSERT_EQ(s.faults.size(), 6u);
  const FaultSpec& d = s.faults[0];
  EXPECT_EQ(d.type, FaultSpec::Type::delay);
  EXPECT_EQ(d.target, "sensors");
  EXPECT_EQ(d.topic, "qvsim/measurement/vector");
  EXPECT_EQ(d.at_s, 10.0);
  EXPECT_EQ(d.duration_s, 5.0);
  EXPECT_EQ(d.delay_s, 0.2);
  EXPECT_EQ(s.faults[1].type, FaultSpec::Type::drop);
  EXPECT_EQ(s.faults[1].probability, 0.25);
  EXPECT_EQ(s.faults[2].type, FaultSpec::Type::duplicate);
  EXPECT_EQ(s.faults[3].type, FaultSpec::Type::reorder);
  EXPECT_EQ(s.faults[3].topic, "qvsim/state");
  const FaultSpec& l = s.faults[4];
  EXPECT_EQ(l.type, FaultSpec::Type::loss);
  EXPECT_EQ(l.peer, "dynamics");
  EXPECT_DOUBLE_EQ(l.probability, 0.3);
  EXPECT_TRUE(is_network_fault(l.type));
  EXPECT_EQ(s.faults[5].type, FaultSpec::Type::partition);
  EXPECT_EQ(s.faults[5].duration_s, 10.0);
  EXPECT_TRUE(is_topic_fault(d.type));
  EXPECT_FALSE(is_topic_fault(l.type));
  EXPECT_STREQ(fault_type_name(FaultSpec::Type::reorder), "reorder");
}

TEST(SimScenarioFaults, RefusesWrongKeysTopicsAndRanges) {
  std::string y = with_faults("  f: {type: delay, target: sensors, topic: qvsim/state, at_s: 1, duration_s: 1, delay_s: 0.1}\n");
  expect_refused(y, "topic: qvsim/state", "faults.f.topic", "expected one of qvsim/measurement/vector");
  y = with_faults("  f: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1}\n");
  expect_refused(y, "f: {", "faults.f.delay_s", "required key is missing");
  y = with_faults(
      "  f: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, delay_s: 61}\n");
  expect_refused(y, "delay_s: 61", "faults.f.delay_s", "must be at most 60");
  y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, probability: 1.5}\n");
  expect_refused(y, "probability: 1.5", "faults.f.probability", "must be at most 1");
  y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1.005, "
      "probability: 0.5}\n");
  expect_refused(y, "duration_s: 1.005", "faults.f.duration_s", "whole multiple of dynamics.tick_s");
  y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, delay_s: 0.1}\n");
  expect_refused(y, "delay_s", "faults.f.delay_s", "unknown key");
  y = with_faults("  f: {type: loss, target: sensors, peer: sensors, at_s: 1, duration_s: 1, percent: 30}\n");
  expect_refused(y, "peer: sensors", "faults.f.peer", "must differ from target");
  y = with_faults("  f: {type: loss, target: sensors, peer: dynamics, at_s: 1, duration_s: 1, percent: 130}\n");
  expect_refused(y, "percent: 130", "faults.f.percent", "must be at most 100");
  y = with_faults("  f: {type: partition, target: router, at_s: 1, duration_s: 1}\n");
  expect_refused(y, "target: router", "faults.f.target", "expected one of");
  y = with_faults("  f: {type: partition, target: sensors, at_s: 1, duration_s: 1, topic: qvsim/state}\n");
  expect_refused(y, "topic", "faults.f.topic", "unknown key");
  y = with_faults("  f: {type: jam, target: sensors, at_s: 1, duration_s: 1}\n");
  expect_refused(y, "type: jam", "faults.f.type", "expected one of kill, pause, delay, drop");
}

TEST(SimScenarioFaults, LockstepRefusesWhatWouldStallTheBarrier) {
  // A dropped measurement is never delivered: the estimator's barrier would wait its timeout.
  std::string y = with_faults(
      "  f: {type: drop, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, probability: 0.5}\n",
      true);
  expect_refused(y, "type: drop", "faults.f.type", "drop needs lockstep: false");
  // Status heartbeats are not waited for.
  EXPECT_NO_THROW(parse_sim_scenario(
      with_faults("  f: {type: drop, target: dynamics, topic: qvsim/status, at_s: 1, duration_s: 1, probability: 1}\n",
                  true),
      "good.yaml"));
  // Every delayed sample holds the loop: the bound must cover twice the delay.
  y = with_faults(
      "  f: {type: delay, target: sensors, topic: qvsim/measurement/vector, at_s: 1, duration_s: 1, delay_s: 6}\n",
      true);
  expect_refused(y, "lockstep_timeout_s", "dynamics.lockstep_timeout_s", "twice the outage of fault 'f'");
  y = with_faults("  f: {type: partition, target: sensors, at_s: 1, duration_s: 6}\n", true);
  expect_refused(y, "lockstep_timeout_s", "dynamics.lockstep_timeout_s", "twice the outage of fault 'f'");
}

}  // namespace
}  // namespace qvsim::core
