// The fault table of `qvsim report RUNDIR` from a summary.json written by hand in the shape
// launch/fault_metrics writes: each kind of fault in words, and what is missing left out.
#include "report/fault_rows.hpp"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::report {
namespace {

core::Json summary_with(const char* faults_json) {
  return core::Json::parse(std::string(R"({"complete": true, "faults": )") + faults_json + "}");
}

TEST(FaultRows, AKillItsDetectionAndItsRecoveryInWords) {
  const std::vector<FaultRow> rows = fault_rows(summary_with(R"({
    "estimator_crash": {"type": "kill", "target": "estimator", "at_s": 10.0, "injected": true,
                        "restart_after_s": 1.0, "time_s": 10.0, "detection_latency_s": 0.102,
                        "detected_by": "watchdog: estimate silent for 0.1 s", "back_after_s": 1.0076,
                        "recovery_s": 1.1093, "reconverged_sim_s": 1.0}})"));
  ASSERT_EQ(rows.size(), 1u);
  const FaultRow& r = rows[0];
  EXPECT_EQ(r.name, "estimator_crash");
  EXPECT_EQ(r.what, "kill estimator, restart after 1 s");
  EXPECT_EQ(r.at, "sim 10 s");
  EXPECT_EQ(r.detection, "0.102 s (watchdog: estimate silent for 0.1 s)");
  EXPECT_EQ(r.recovery, "back 1.01 s, recovered 1.11 s, estimate < 1° after 1 s sim");
  EXPECT_EQ(r.effect, "");
}

TEST(FaultRows, TopicAndNetworkFaultsSayWhatTheReceiversCounted) {
  const std::vector<FaultRow> rows = fault_rows(summary_with(R"({
    "late": {"type": "delay", "target": "sensors", "topic": "qvsim/measurement/vector", "injected": true,
             "time_s": 20.0, "duration_s": 5.0, "delay_s": 0.2,
             "shim": {"delayed": 10, "dropped": 0}, "receivers": {"estimator": {"late_replayed": 10}}},
    "cut": {"type": "loss", "target": "controller", "peer": "dynamics", "percent": 30.0, "injected": true,
            "time_s": 30.0, "duration_s": 6.0, "unmatched_after_s": 2.5, "dropped_packets": 120,
            "commands_published": 60, "commands_accepted": 60, "recorder_command": {"accepted": 60}},
    "never": {"type": "pause", "target": "sensors", "duration_s": 1.0, "injected": false},
    "refused": {"type": "partition", "target": "dynamics", "duration_s": 8.0, "skipped": "no deployment"}})"));
  ASSERT_EQ(rows.size(), 4u);  // in the summary's order
  EXPECT_EQ(rows[0].name, "late");
  EXPECT_EQ(rows[0].what, "delay sensors qvsim/measurement/vector, 0.2 s for 5 s sim");
  EXPECT_EQ(rows[0].effect, "shim: delayed 10, dropped 0; estimator: late_replayed 10");
  EXPECT_EQ(rows[1].what, "loss controller ↔ dynamics 30% for 6 s");
  EXPECT_EQ(rows[1].detection, "; DDS unmatched after 2.5 s");
  EXPECT_EQ(rows[1].effect,
            "nft dropped 120 packets; commands published 60, accepted 60; recorder qvsim/command: accepted 60");
  EXPECT_EQ(rows[2].at, "not injected");
  EXPECT_EQ(rows[3].at, "skipped: no deployment");
}

TEST(FaultRows, ASummaryWithoutFaultsGivesNoRows) {
  EXPECT_TRUE(fault_rows(core::Json::parse(R"({"complete": false})")).empty());
  EXPECT_TRUE(fault_rows(summary_with("[]")).empty());
  EXPECT_TRUE(fault_rows(core::Json::parse("null")).empty());
}

}  // namespace
}  // namespace qvsim::report
