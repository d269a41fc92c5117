#pragma once
// The system tests' check of a fault's recovery from the recording (report/fault_recovery.hpp):
// run.mcap must show the target's every stream come back, the outage bounded, and the loop flowing
// again, and those figures must agree with what the launcher's monitor computed live
// (summary.json faults.NAME) within the tolerances fault_recovery.hpp states and explains.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/json_file.hpp"
#include "report/fault_recovery.hpp"
#include "run_json.hpp"

namespace qvsim::testing {

/// A service is back within this long after its restart or SIGCONT: the loader's allowance for a
/// restarted process to start and catch up (docs/services.md, "Lockstep and faults").
inline constexpr double kRestartAllowance_s = 5.0;

/// What check_fault_recovery measured, for the test's own asserts.
struct RecoveryCheck final {
  report::FaultRecovery recorded;
  double monitor_back_after_s = std::nan("");
  double monitor_recovery_s = std::nan("");
};

/// Fault `name` in `recoveries` checked against `summary` (summary.json): found and measured, of
/// the summary's kind and target; every stream of the target that was publishing before the
/// injection published again, not before the launcher brought the service back, each silent at
/// least `down_s` (the wall time the service was dead or stopped), the last of them back within
/// kRestartAllowance_s of its return; the recorded return equal to summary back_after_s within
/// kBackTolerance_s; the recorded recovery present and the monitor's recovery_s within
/// [−kRecoveryEarlyTolerance_s, +kRecoveryLateTolerance_s] of it (network faults:
/// −kNetworkRecoveryEarlyTolerance_s). `lockstep`: the sim-time gap of every stream the barrier
/// waits for at most its period (the loop stood still). Prints the figures as "[ measured ]".
inline void check_fault_recovery(const std::vector<report::FaultRecovery>& recoveries, const core::Json& summary,
                                 const std::string& name, double down_s, bool lockstep, RecoveryCheck* out = nullptr) {
  RecoveryCheck scratch;
  RecoveryCheck& c = out ? *out : scratch;
  const auto it = std::find_if(recoveries.begin(), recoveries.end(), [&](const auto& f) { return f.name == name; });
  const core::Json& faults = summary.at("faults");
  if (it == recoveries.end() || !faults.contains(name) || !faults.at(name).is_object()) {
    ADD_FAILURE() << name << ": " << (it == recoveries.end() ? "no injection Event in run.mcap" : "not in summary.json");
    return;
  }
  const core::Json& s = faults.at(name);
  const report::FaultRecovery& f = *it;
  c.recorded = f;
  EXPECT_EQ(f.skipped, "") << name;
  EXPECT_EQ(f.kind, s.at("type").get<std::string>()) << name;
  EXPECT_EQ(f.target, s.at("target").get<std::string>()) << name;
  EXPECT_FALSE(f.streams.empty()) << name << ": no stream of " << f.target << " before the injection";
  c.monitor_back_after_s = number(s, "back_after_s");
  c.monitor_recovery_s = number(s, "recovery_s");
  std::ostringstream streams;
  streams << std::fixed << std::setprecision(3);
  for (const report::StreamOutage& o : f.streams) {
    ASSERT_TRUE(o.first_after.has_value()) << name << ": " << o.topic << " of " << f.target << " never came back";
    EXPECT_GE(*o.resumed_after_s, c.monitor_back_after_s - report::kBackTolerance_s)
        << name << ": " << o.topic << " published again before the launcher brought " << f.target << " back";
    EXPECT_GE(*o.silent_s, down_s - report::kBackTolerance_s) << name << ": " << o.topic;
    // qvsim/status is a keep-last-1 heartbeat: a reader matching a new process may get only its
    // newest sample, so its sim gap says nothing about the loop.
    // A killed service's samples still in flight die with it, and the recorder is no barrier
    // partner (a CI run's controller kill: 2 s of commands never reached it while the digest,
    // checked by the caller, showed the loop had not moved on): so the sim gap of a killed
    // service's streams says nothing about the loop either; a pause loses nothing.
    if (lockstep && o.topic != "qvsim/status" && f.kind != "kill") {
      EXPECT_LE(*o.sim_gap_s, o.step_sim_s + 1e-9)
          << name << ": " << o.topic << " skipped sim time while " << f.target << " was down (lockstep)";
    }
    streams << " " << o.topic << " silent " << *o.silent_s << " s, sim gap " << *o.sim_gap_s << " s (period "
            << o.step_sim_s << ");";
  }
  ASSERT_TRUE(f.back_after_s.has_value()) << name << ": no restart/resume Event in run.mcap";
  EXPECT_NEAR(*f.back_after_s, c.monitor_back_after_s, report::kBackTolerance_s) << name;
  ASSERT_TRUE(f.streams_back_after_s.has_value()) << name;
  EXPECT_LE(*f.streams_back_after_s, c.monitor_back_after_s + kRestartAllowance_s) << name;
  ASSERT_TRUE(f.recovered_after_s.has_value()) << name << ": the loop never flowed again in run.mcap";
  const double late = c.monitor_recovery_s - *f.recovered_after_s;
  const bool network = f.kind == "loss" || f.kind == "partition";
  const double early = network ? report::kNetworkRecoveryEarlyTolerance_s : report::kRecoveryEarlyTolerance_s;
  // A network fault's monitor rule also waits for its status readers to see the cut-off writers
  // matched and alive again, which the recording cannot show and which may follow the first
  // samples by up to a liveliness period: the monitor's own rematch time bounds that part.
  // (Only a partition's summary has a rematch time: a loss cuts no match.)
  const double rematch_s = f.kind == "partition" ? number(s, "rematched_after_heal_s") : 0.0;
  // In real time the recorder and the monitor each discover a restarted writer on their own (a CI
  // run: the monitor had the new estimator's first estimate 0.21 s before the recorder; another,
  // 0.59 s after): the recovery times agree only up to two discovery times, which no fixed bound
  // holds. In lockstep the writers wait for both readers (the barrier's extra readers), so there
  // the figures must agree.
  if (lockstep) {
    EXPECT_GE(late, -early) << name << ": monitor " << c.monitor_recovery_s << " s, recorded "
                            << *f.recovered_after_s << " s";
    EXPECT_LE(late, report::kRecoveryLateTolerance_s + (std::isnan(rematch_s) ? 0.0 : rematch_s))
        << name << ": monitor " << c.monitor_recovery_s << " s, recorded " << *f.recovered_after_s
        << " s, monitor's rematch " << rematch_s << " s after the heal";
  }
  std::cout << std::fixed << std::setprecision(4) << "[ measured ] " << name << ": back " << *f.back_after_s
            << " s (monitor " << c.monitor_back_after_s << ", diff " << *f.back_after_s - c.monitor_back_after_s
            << "); streams back " << *f.streams_back_after_s << " s;" << streams.str() << " recovered "
            << *f.recovered_after_s << " s (monitor " << c.monitor_recovery_s << ", monitor later by " << late << ")\n"
            << std::defaultfloat;
}

}  // namespace qvsim::testing
