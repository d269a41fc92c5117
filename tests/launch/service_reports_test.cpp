// The services' summary files read back into typed figures: members found where the services
// write them (services/*/to_json), rejections summed over every service, and what a missing,
// broken or mistyped file does.
#include "launch/service_reports.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace qvsim::launch {
namespace {

using Files = std::map<std::string, std::optional<core::Json>, std::less<>>;

core::Json dynamics_json() {
  return core::Json::parse(R"({"service":"dynamics","ok":true,"failure":"","last_tick":30000,
    "commands_applied":3000,"commands_bad_wheel_count":2,"stale_command_ticks":4,
    "tick_jitter_p50_s":1e-5,"tick_jitter_p99_s":3e-5,"truth_sha256":"ab12","resumed_from_tick":-1,
    "command_in":{"accepted":3000,"rejected_total":5,"rejected":{"nan":5}}})");
}

TEST(ServiceReports, ReadsEachFigureFromTheServiceThatWritesIt) {
  Files files;
  files["dynamics"] = dynamics_json();
  files["controller"] = core::Json::parse(
      R"({"ok":true,"pointing_start_s":12.5,"stale_inputs":7,"inputs_out_of_order":1,"inputs_bad_time":2})");
  files["estimator"] = core::Json::parse(R"({"ok":false,"failure":"lockstep: no measurement for tick 40 within 10 s",
    "counters":{"updates":300},"vector_rejected":{"norm":3,"nan":1}})");
  files["recorder"] = core::Json::parse(R"({"ok":true,"messages":10209,"bytes":2540000,"lost":0,"missing_allowed":3,"chunks":3})");
  const ServiceReports r = parse_service_reports(files);
  EXPECT_EQ(r.last_tick, 30000u);
  EXPECT_EQ(r.truth_sha256, "ab12");
  EXPECT_EQ(r.commands_applied, 3000u);
  EXPECT_EQ(r.stale_command_ticks, 4u);
  EXPECT_DOUBLE_EQ(r.tick_jitter_p99_s.value(), 3e-5);
  EXPECT_EQ(r.resumed_from_tick, -1);
  EXPECT_DOUBLE_EQ(r.pointing_start_s.value(), 12.5);
  EXPECT_EQ(r.stale_inputs, 7u);
  EXPECT_EQ(r.estimator_updates, 300u);
  EXPECT_EQ(r.recorder.messages, 10209u);
  EXPECT_EQ(r.recorder.missing_allowed, 3u);
  EXPECT_TRUE(r.of("dynamics").ok);
  EXPECT_FALSE(r.of("estimator").ok);
  EXPECT_EQ(r.of("estimator").failure, "lockstep: no measurement for tick 40 within 10 s");
  // dynamics: 5 by its reader + 2 bad wheel counts; estimator: 3 + 1 by its checks; controller 1 + 2.
  EXPECT_EQ(r.of("dynamics").rejected_samples, 7u);
  EXPECT_EQ(r.of("estimator").rejected_samples, 4u);
  EXPECT_EQ(r.of("controller").rejected_samples, 3u);
  EXPECT_EQ(r.rejected_samples(), 14u);
}

TEST(ServiceReports, AServiceThatWroteNothingHasEmptyFigures) {
  Files files;
  files["dynamics"] = std::nullopt;  // killed before it wrote
  files["controller"] = core::Json::parse(R"({"ok":true})");
  const ServiceReports r = parse_service_reports(files);
  EXPECT_FALSE(r.of("dynamics").written);
  EXPECT_FALSE(r.of("dynamics").ok);
  EXPECT_FALSE(r.last_tick.has_value());
  EXPECT_TRUE(r.truth_sha256.empty());
  EXPECT_FALSE(r.tick_jitter_p50_s.has_value());
  EXPECT_TRUE(r.of("controller").written);
  EXPECT_FALSE(r.of("sensors").written);  // not in the files at all
}

TEST(ServiceReports, AMemberOfTheWrongTypeIsLeftEmptyAndNamedWithItsService) {
  Files files;
  core::Json d = dynamics_json();
  d["last_tick"] = "30000";
  d["commands_applied"] = "many";
  files["dynamics"] = d;
  const ServiceReports r = parse_service_reports(files);
  EXPECT_FALSE(r.last_tick.has_value()) << "a text last_tick was read as a number";
  EXPECT_EQ(r.commands_applied, 0u);
  EXPECT_EQ(r.truth_sha256, d["truth_sha256"].get<std::string>());  // the other figures still read
  const std::string& why = r.of("dynamics").unreadable;
  EXPECT_NE(why.find("dynamics.json /last_tick: "), std::string::npos) << why;
  EXPECT_NE(why.find("; dynamics.json /commands_applied: "), std::string::npos) << why;
  EXPECT_TRUE(r.of("dynamics").written);
}

TEST(ServiceReports, ReadsTheFilesOfARunDirectoryAndKeepsWhyABrokenOneWasSkipped) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "qvsim_service_reports_test";
  std::filesystem::remove_all(dir);
  core::write_json_file(dir.string(), "dynamics", dynamics_json());
  std::ofstream(dir / "estimator.json") << R"({"ok":true,"counters":{"upd)";  // killed while writing
  const ServiceReports r = read_service_reports(dir);
  EXPECT_EQ(r.last_tick, 30000u);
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
