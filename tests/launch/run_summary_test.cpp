// summary.json judged from synthetic facts: a complete run, a stopped one, and each cause of an
// incomplete run in its order of precedence; the members a script reads, with their values.
#include "launch/run_summary.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace qvsim::launch {
namespace {

constexpr double kTick = 0.01;

/// A 300 s lockstep run of four services that all exited 0, dynamics at its last tick.
RunFacts complete_run() {
  RunFacts f;
  f.scenario = "scenarios/demo.yaml";
  f.seed = 42;
  f.duration_s = 300.0;
  f.tick_s = kTick;
  f.lockstep = true;
  f.domain = 7;
  f.wall_s = 20.0;
  for (const char* s : {"estimator", "controller", "sensors", "dynamics"}) {
    f.outcomes.push_back(ServiceOutcome{s, bus::BackendKind::cyclone, 0, 0, std::nullopt});
    f.reports.services[s].written = true;
    f.reports.services[s].ok = true;
  }
  f.reports.dynamics.emplace();
  f.reports.dynamics->last_tick = 30000;
  f.reports.dynamics->truth_sha256 = "30fde6bf";
  f.monitor.truth_samples = 30001;
  f.monitor.estimates_matched = 300;
  f.monitor.attitude_error_deg_final = 0.08;
  return f;
}

TEST(RunSummary, ACompleteRunHasNoReasonAndItsFiguresInPlace) {
  const RunSummary s = summarize(complete_run());
  EXPECT_TRUE(s.complete);
  EXPECT_FALSE(s.incomplete.has_value());
  EXPECT_EQ(s.ticks, 30001u);
  EXPECT_DOUBLE_EQ(s.sim_time_s, 300.0);
  const core::Json j = to_json(s);
  EXPECT_TRUE(j.at("complete").get<bool>());
  EXPECT_FALSE(j.contains("incomplete"));
  EXPECT_EQ(j.at("truth_sha256"), "30fde6bf");
  EXPECT_DOUBLE_EQ(j.at("real_time_factor").get<double>(), 15.0);
  EXPECT_EQ(j.at("estimates_matched"), 300);
  EXPECT_EQ(j.at("services").at("dynamics").at("backend"), "cyclone");
  // Not measured: null in the file, never 0.
  EXPECT_TRUE(core::Json::parse(core::json_text(j)).at("attitude_error_deg_rms").is_null());
  EXPECT_FALSE(j.contains("faults"));
  EXPECT_FALSE(j.contains("recording"));
  EXPECT_EQ(j.begin().key(), "scenario");  // in the documented order
}

TEST(RunSummary, AProcessCpuTimeIsGivenInAllAndPerSimulatedSecondAThreadHasNone) {
  RunFacts f = complete_run();
  f.outcomes[3].cpu_s = 1.5;  // dynamics, a process: 1.5 s CPU over 300 s of sim time
  const core::Json j = to_json(summarize(f));
  EXPECT_DOUBLE_EQ(j.at("services").at("dynamics").at("cpu_s").get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j.at("services").at("dynamics").at("cpu_s_per_sim_s").get<double>(), 0.005);
  EXPECT_FALSE(j.at("services").at("estimator").contains("cpu_s")) << "a thread's CPU is not its own: not 0, absent";
}

TEST(RunSummary, AStoppedRunSaysSoEvenWhenAServiceAlsoFailed) {
  RunFacts f = complete_run();
  f.stopped = true;
  f.reports.dynamics->last_tick = 9599;
  f.reports.services["estimator"].failure = "lockstep: no measurement for tick 9600 within 10 s";
  const RunSummary s = summarize(std::move(f));
  ASSERT_FALSE(s.complete);
  ASSERT_TRUE(s.incomplete.has_value());
  EXPECT_EQ(s.incomplete->reason, "stopped (a signal or --timeout) before the last tick");
  EXPECT_EQ(s.incomplete->service, "");
  EXPECT_DOUBLE_EQ(s.sim_time_s, 95.99);  // the last completed tick, not zero
  const core::Json j = to_json(s);
  EXPECT_EQ(j.at("incomplete").at("last_tick"), 9599);
  EXPECT_EQ(j.at("incomplete").at("expected_last_tick"), 30000);
  EXPECT_TRUE(j.at("stopped").get<bool>());
}

TEST(RunSummary, AServiceThatSaidWhyItFailedIsNamedWithItsReason) {
  RunFacts f = complete_run();
  f.reports.dynamics->last_tick = 9599;
  f.outcomes[0].exit_code = 1;  // the estimator
  f.outcomes[3].exit_code = 3;  // the dynamics, without a reason
  f.reports.services["estimator"].failure = "lockstep: no measurement for tick 9600 within 10 s";
  const RunSummary s = summarize(std::move(f));
  ASSERT_TRUE(s.incomplete.has_value());
  EXPECT_EQ(s.incomplete->reason, "lockstep: no measurement for tick 9600 within 10 s");
  EXPECT_EQ(s.incomplete->service, "estimator");
}

TEST(RunSummary, AnErrorExitWithoutAReasonIsNamedByItsCode) {
  RunFacts f = complete_run();
  f.outcomes[1].exit_code = 3;  // the controller
  const RunSummary s = summarize(std::move(f));
  ASSERT_TRUE(s.incomplete.has_value());
  EXPECT_EQ(s.incomplete->reason, "exited with code 3");
  EXPECT_EQ(s.incomplete->service, "controller");
}

TEST(RunSummary, ADynamicsThatEndedShortIsTheReasonWhenNoOneFailed) {
  RunFacts f = complete_run();
  f.reports.dynamics->last_tick = 29999;
  const RunSummary s = summarize(std::move(f));
  ASSERT_TRUE(s.incomplete.has_value());
  EXPECT_EQ(s.incomplete->reason, "the dynamics ended before the last tick");
  EXPECT_EQ(s.incomplete->service, "dynamics");
  EXPECT_EQ(s.ticks, 30000u);
}

TEST(RunSummary, WithoutTheDynamicsFileTheMonitorsTruthGivesTheTime) {
  RunFacts f = complete_run();
  f.reports.dynamics.reset();  // dynamics killed, never wrote dynamics.json
  f.monitor.truth_samples = 4801;
  f.monitor_sim_time_s = 48.0;
  const RunSummary s = summarize(std::move(f));
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(s.ticks, 4801u);
  EXPECT_DOUBLE_EQ(s.sim_time_s, 48.0);
  const core::Json j = to_json(s);
  EXPECT_EQ(j.at("incomplete").at("last_tick"), -1);
  EXPECT_EQ(j.at("truth_sha256"), "");
}

TEST(RunSummary, FaultsRecordingAndDeploymentSectionsAppearWhenTheRunHadThem) {
  RunFacts f = complete_run();
  f.had_faults = true;
  f.faults["kill_estimator"] = {{"type", "kill"}, {"recovery_s", 1.2}};
  f.continuity.replayed_ticks = 120;
  f.reports.dynamics->resumed_from_tick = 9000;
  f.recording_file = "/tmp/out/run.mcap";
  f.reports.recorder.emplace().messages = 10209;
  f.deployment = "deploy/hosts/four.yaml";
  f.namespaces["dynamics"] = "qvsim-h1";
  f.resources = {{"dynamics", {{"rss_kb_max", 20000}}}};
  const core::Json j = to_json(summarize(std::move(f)));
  EXPECT_EQ(j.at("faults").at("kill_estimator").at("recovery_s"), 1.2);
  EXPECT_EQ(j.at("truth_continuity").at("replayed_ticks"), 120);
  EXPECT_EQ(j.at("truth_continuity").at("resumed_from_tick"), 9000);
  EXPECT_EQ(j.at("recording").at("file"), "/tmp/out/run.mcap");
  EXPECT_EQ(j.at("recording").at("messages"), 10209);
  EXPECT_EQ(j.at("deployment"), "deploy/hosts/four.yaml");
  EXPECT_EQ(j.at("namespaces").at("dynamics"), "qvsim-h1");
  EXPECT_EQ(j.at("resources").at("dynamics").at("rss_kb_max"), 20000);
}

TEST(RunSummary, AnInProcessRunNamesNoVendorPerService) {
  RunFacts f = complete_run();
  f.inproc = true;
  f.monitor_backend = bus::BackendKind::inproc;
  const core::Json j = to_json(summarize(std::move(f)));
  EXPECT_EQ(j.at("services").at("sensors").at("backend"), "inproc");
  EXPECT_EQ(j.at("monitor_backend"), "inproc");
}

}  // namespace
}  // namespace qvsim::launch
