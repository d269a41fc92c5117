// The services' summary files read back into the services' own summary types: every service's
// summary reads back as it was written (the same field list writes and reads it), rejections are
// summed over every service's readers, own checks and fault listener, and what a missing, broken,
// mistyped or failed file does.
#include "launch/service_reports.hpp"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

namespace qvsim::launch {
namespace {

using Files = std::map<std::string, std::optional<core::Json>, std::less<>>;
using messages::Reason;

std::size_t at(Reason r) { return static_cast<std::size_t>(r); }

/// A summary file's content as the service writes it, read back from its text.
core::Json file_of(const std::string& service, const core::Json& body, bool ok = true) {
  services::SummaryEnvelope envelope{.service = service, .ok = ok};
  return core::Json::parse(services::summary_json(envelope, body).dump());
}

services::DynamicsSummary dynamics() {
  services::DynamicsSummary d;
  d.last_tick = 30000;
  d.steps = 30000;
  d.commands_applied = 3000;
  d.commands_bad_wheel_count = 2;
  d.stale_command_ticks = 4;
  d.jitter_p50_s = 1e-5;
  d.jitter_p99_s = 3e-5;
  d.pacing = services::PacingReport{.timer_slack_ns = 1000, .fifo = true, .refused = "mlockall: EPERM"};
  d.truth_sha256 = "ab12";
  d.resumed_from_tick = 9000;
  d.final_state.t_s = 300.0;
  d.final_state.q_BN = physics::Quat(0.5, 0.5, -0.5, 0.5);
  d.final_state.omega_BN_B = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  d.final_wheel_momenta_N_m_s = Eigen::Vector3d(0.1, 0.2, -0.3);
  d.final_H_N = Eigen::Vector3d(4, 5, 6);
  d.command_stats.accepted = 3000;
  d.command_stats.rejected[at(Reason::non_finite)] = 5;
  d.command_stats.last_rejection = messages::Verdict::fail(Reason::non_finite, "torque_B");
  d.state_stats.published = 30001;
  return d;
}

services::EstimatorSummary estimator() {
  services::EstimatorSummary e;
  e.filter = "vi-s";
  e.start_time_s = 1.5;
  e.vector_rejected[at(Reason::out_of_range)] = 3;
  e.vector_rejected[at(Reason::non_finite)] = 1;
  e.counters.updates = 300;
  e.counters.late_replayed = 7;
  e.last_output_tick = 29990;
  e.nis_per_dof_mean = 1.02;
  return e;
}

services::ControllerSummary controller() {
  services::ControllerSummary c;
  c.pointing_start_s = 12.5;
  c.stale_inputs = 7;
  c.inputs_out_of_order = 1;
  c.inputs_bad_time = 2;
  c.final_mode = services::ControlMode::pointing;
  return c;
}

services::RecorderSummary recorder() {
  services::RecorderSummary r;
  r.files = {"out/run.mcap", "out/run_001.mcap"};
  r.messages = 10209;
  r.missing_allowed = 3;
  r.chunks = 3;
  r.topics["qvsim/state"] = services::TopicRecord{.messages = 30001, .bytes = 4'000'000, .writers = 1};
  return r;
}

TEST(ServiceReports, EverySummaryReadsBackAsItWasWritten) {
  services::SensorsSummary sensors;
  sensors.truth_taken = 30001;
  sensors.truth_rejected[at(Reason::bad_header)] = 1;
  sensors.last_tick = 30000;
  const ServiceReports r = parse_service_reports({{"dynamics", file_of("dynamics", to_json(dynamics()))},
                                                  {"sensors", file_of("sensors", to_json(sensors))},
                                                  {"estimator", file_of("estimator", to_json(estimator()))},
                                                  {"controller", file_of("controller", to_json(controller()))},
                                                  {"recorder", file_of("recorder", to_json(recorder()))}});
  ASSERT_TRUE(r.dynamics && r.sensors && r.estimator && r.controller && r.recorder);
  // Written again, each is the file it was read from: nothing lost, nothing renamed. (The last
  // rejection's text is derived, written only.)
  services::DynamicsSummary written = dynamics();
  written.command_stats.last_rejection = messages::Verdict{};
  EXPECT_EQ(to_json(*r.dynamics), to_json(written));
  EXPECT_EQ(to_json(*r.sensors), to_json(sensors));
  EXPECT_EQ(to_json(*r.estimator), to_json(estimator()));
  EXPECT_EQ(to_json(*r.controller), to_json(controller()));
  EXPECT_EQ(to_json(*r.recorder), to_json(recorder()));
  for (const char* name : {"dynamics", "sensors", "estimator", "controller", "recorder"}) {
    EXPECT_TRUE(r.of(name).written) << name;
    EXPECT_TRUE(r.of(name).ok) << name;
    EXPECT_EQ(r.of(name).unreadable, "") << name;
  }
  // A few members by value, through their codecs and nested types.
  EXPECT_EQ(r.last_tick(), 30000u);
  EXPECT_EQ(r.dynamics->resumed_from_tick, std::optional<std::uint64_t>(9000));
  EXPECT_EQ(r.dynamics->pacing->refused, "mlockall: EPERM");
  EXPECT_EQ(r.dynamics->final_state.q_BN.coeffs(), dynamics().final_state.q_BN.coeffs());
  EXPECT_EQ(r.dynamics->command_stats.rejected[at(Reason::non_finite)], 5u);
  EXPECT_EQ(r.controller->final_mode, services::ControlMode::pointing);
  EXPECT_EQ(r.estimator->start_time_s, std::optional<double>(1.5));
  EXPECT_EQ(r.recorder->files.size(), 2u);
  EXPECT_EQ(r.recorder->topics.at("qvsim/state").bytes, 4'000'000u);
}

TEST(ServiceReports, AnOptionalMemberThatWasNotWrittenReadsBackEmpty) {
  services::DynamicsSummary fresh = dynamics();
  fresh.resumed_from_tick.reset();
  fresh.pacing.reset();
  const ServiceReports r = parse_service_reports({{"dynamics", file_of("dynamics", to_json(fresh))}});
  ASSERT_TRUE(r.dynamics);
  EXPECT_FALSE(r.dynamics->resumed_from_tick.has_value());
  EXPECT_FALSE(r.dynamics->pacing.has_value());
  EXPECT_EQ(r.of("dynamics").unreadable, "");
}

TEST(ServiceReports, RejectionsAreSummedOverReadersOwnChecksAndTheFaultListener) {
  services::SummaryEnvelope sensors_envelope{.service = "sensors", .ok = true};
  sensors_envelope.fault_shim.emplace();
  sensors_envelope.fault_shim->fault_in.rejected[at(Reason::unknown_code)] = 1;
  services::SensorsSummary sensors;
  sensors.truth_in.rejected[at(Reason::bad_header)] = 2;
  sensors.truth_rejected[at(Reason::inconsistent)] = 3;
  const ServiceReports r = parse_service_reports(
      {{"dynamics", file_of("dynamics", to_json(dynamics()))},
       {"estimator", file_of("estimator", to_json(estimator()))},
       {"controller", file_of("controller", to_json(controller()))},
       {"sensors", core::Json::parse(services::summary_json(sensors_envelope, to_json(sensors)).dump())}});
  // dynamics: 5 by its reader + 2 bad wheel counts; estimator: 3 + 1 by its checks; controller:
  // 1 out of order + 2 bad times; sensors: 2 by its reader + 3 by its checks + 1 by its listener.
  EXPECT_EQ(r.of("dynamics").rejected_samples, 7u);
  EXPECT_EQ(r.of("estimator").rejected_samples, 4u);
  EXPECT_EQ(r.of("controller").rejected_samples, 3u);
  EXPECT_EQ(r.of("sensors").rejected_samples, 6u);
  EXPECT_EQ(r.rejected_samples(), 20u);
}

TEST(ServiceReports, AServiceThatWroteNothingHasNoSummary) {
  Files files;
  files["dynamics"] = std::nullopt;  // killed before it wrote
  files["controller"] = file_of("controller", to_json(controller()));
  const ServiceReports r = parse_service_reports(files);
  EXPECT_FALSE(r.of("dynamics").written);
  EXPECT_FALSE(r.of("dynamics").ok);
  EXPECT_FALSE(r.dynamics.has_value());
  EXPECT_FALSE(r.last_tick().has_value());
  EXPECT_TRUE(r.of("controller").written);
  EXPECT_FALSE(r.of("sensors").written);  // not in the files at all
}

TEST(ServiceReports, AMemberOfTheWrongTypeIsNamedAndTheRestStillRead) {
  core::Json d = file_of("dynamics", to_json(dynamics()));
  d["last_tick"] = "30000";
  d["commands_applied"] = -3;
  d.erase("truth_sha256");
  const ServiceReports r = parse_service_reports({{"dynamics", d}});
  ASSERT_TRUE(r.dynamics);
  EXPECT_EQ(r.dynamics->last_tick, 0u) << "a text last_tick was read as a number";
  EXPECT_EQ(r.dynamics->commands_applied, 0u) << "a negative count was read as unsigned";
  EXPECT_EQ(r.dynamics->stale_command_ticks, 4u);  // the other members still read
  const std::string& why = r.of("dynamics").unreadable;
  EXPECT_NE(why.find("dynamics.json/last_tick: string where an integer belongs"), std::string::npos) << why;
  EXPECT_NE(why.find("; dynamics.json/commands_applied: "), std::string::npos) << why;
  EXPECT_NE(why.find("dynamics.json/truth_sha256: missing"), std::string::npos) << why;
  EXPECT_TRUE(r.of("dynamics").written);
}

TEST(ServiceReports, ABodyThatThrewLeavesItsErrorAsTheFailureAndNoSummary) {
  services::SummaryEnvelope envelope{.service = "estimator", .ok = false, .error = "no vector sensor"};
  const ServiceReports r =
      parse_service_reports({{"estimator", core::Json::parse(services::summary_json(envelope, core::Json::object()).dump())}});
  EXPECT_FALSE(r.estimator.has_value());
  EXPECT_FALSE(r.of("estimator").ok);
  EXPECT_EQ(r.of("estimator").failure, "no vector sensor");
  EXPECT_EQ(r.of("estimator").unreadable, "");
}

TEST(ServiceReports, AServiceThatGaveUpSaysWhyInItsOwnWords) {
  services::ControllerSummary c = controller();
  c.ok = false;
  c.failure = "lockstep: no estimate for tick 9600 within 10 s";
  const ServiceReports r = parse_service_reports({{"controller", file_of("controller", to_json(c), false)}});
  EXPECT_FALSE(r.of("controller").ok);
  EXPECT_EQ(r.of("controller").failure, c.failure);
}

TEST(ServiceReports, ReadsTheFilesOfARunDirectoryAndKeepsWhyABrokenOneWasSkipped) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("qvsim_service_reports_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  core::write_json_file(dir.string(), "dynamics", file_of("dynamics", to_json(dynamics())));
  std::ofstream(dir / "estimator.json") << R"({"ok":true,"counters":{"upd)";  // killed while writing
  const ServiceReports r = read_service_reports(dir);
  EXPECT_EQ(r.last_tick(), 30000u);
  EXPECT_TRUE(r.of("dynamics").written);
  EXPECT_FALSE(r.of("estimator").written);
  EXPECT_NE(r.of("estimator").unreadable.find("estimator.json: not JSON"), std::string::npos)
      << r.of("estimator").unreadable;
  EXPECT_FALSE(r.of("controller").written);
  EXPECT_TRUE(r.of("controller").unreadable.empty());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace qvsim::launch
