// Fault measurement (launch/fault_metrics.hpp) on synthetic series whose answers are known by
// construction: the watchdog's bounds and silences, detection by the watchdog and by a service's
// event, the outage, recovery, reconvergence and σ of an estimator kill and of a sensors pause, a
// partition's status-writer figures, and the services' counters of a topic fault.
#include "launch/fault_metrics.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "fault_test_support.hpp"

namespace qvsim::launch {
namespace {

using namespace fault_testing;  // NOLINT(google-build-using-namespace): the tests' support
using core::FaultSpec;

FaultRecord injected(const std::string& name, messages::FaultKind type, const std::string& target, long at) {
  FaultRecord f;
  f.spec.name = name;
  f.spec.type = type;
  f.spec.target = target;
  f.spec.at_s = sim_of_ms(at);
  f.injected = true;
  f.injected_at = at_ms(at);
  f.injected_sim_s = sim_of_ms(at);
  return f;
}

/// Polls every 100 ms in (from_ms, to_ms], as the launcher does; `before_poll(t)` changes the
/// world first. Returns the news with the poll time they came at.
template <class F>
std::vector<std::pair<long, FaultNews>> poll(FaultMetrics& metrics, std::vector<FaultRecord>& faults, SyntheticRun& run,
                                             long from_ms, long to_ms, F before_poll) {
  std::vector<std::pair<long, FaultNews>> out;
  for (long t = from_ms + 100; t <= to_ms; t += 100) {
    run.now_ms = t;
    before_poll(t);
    for (const FaultNews& n : metrics.track(faults, at_ms(t), run)) {
      out.emplace_back(t, n);
    }
  }
  return out;
}

std::vector<std::pair<long, FaultNews>> poll(FaultMetrics& metrics, std::vector<FaultRecord>& faults, SyntheticRun& run,
                                             long from_ms, long to_ms) {
  return poll(metrics, faults, run, from_ms, to_ms, [](long) {});
}

/// summary.json's "faults" as the file has it (NaN written as null).
core::Json json_of(const FaultMetrics& metrics, const std::vector<FaultRecord>& faults, const SyntheticRun& run,
                   const ServiceReports& reports = {}) {
  return core::Json::parse(metrics.to_json(faults, run, reports).dump());
}

TEST(FaultMetrics, TheWatchdogBoundIsThreeTimesTheLargestRecentGapAndAtLeastATenthOfASecond) {
  std::deque<Clock::time_point> steady;
  SyntheticRun::add(steady, 0, 20000, 100);
  EXPECT_NEAR(watchdog_bound_s(steady, at_ms(20000)), 0.3, 1e-9);
  // A 0.5 s gap 5 s before the fault counts; the same gap 15 s before (outside the 10 s history)
  // does not; nor one after the fault.
  std::deque<Clock::time_point> recent;
  SyntheticRun::add(recent, 0, 15000, 100);
  SyntheticRun::add(recent, 15400, 20000, 100);  // 14.9 s → 15.4 s
  EXPECT_NEAR(watchdog_bound_s(recent, at_ms(20000)), 1.5, 1e-9);
  std::deque<Clock::time_point> old;
  SyntheticRun::add(old, 0, 5000, 100);
  SyntheticRun::add(old, 5400, 20000, 100);
  EXPECT_NEAR(watchdog_bound_s(old, at_ms(20000)), 0.3, 1e-9);
  std::deque<Clock::time_point> later = steady;
  later.push_back(at_ms(25000));
  EXPECT_NEAR(watchdog_bound_s(later, at_ms(20000)), 0.3, 1e-9);
  // Fast streams and streams without history get the floor.
  std::deque<Clock::time_point> fast;
  SyntheticRun::add(fast, 0, 20000, 20);
  EXPECT_DOUBLE_EQ(watchdog_bound_s(fast, at_ms(20000)), kWatchdogMinS);
  EXPECT_DOUBLE_EQ(watchdog_bound_s({}, at_ms(20000)), kWatchdogMinS);
  EXPECT_DOUBLE_EQ(watchdog_bound_s({at_ms(19000)}, at_ms(20000)), kWatchdogMinS);
}

TEST(FaultMetrics, ASilenceIsDetectedItsBoundAfterTheLastArrivalEvenIfTheStreamIsBackSince) {
  std::deque<Clock::time_point> s;
  SyntheticRun::add(s, 0, 10200, 100);  // the last arrival at 10.1 s, the fault at 10 s
  EXPECT_FALSE(silence_detected_after_s(s, 0.3, at_ms(10000), at_ms(10300)));  // silent for 0.2 s so far
  const auto detected = silence_detected_after_s(s, 0.3, at_ms(10000), at_ms(10500));
  ASSERT_TRUE(detected);
  EXPECT_NEAR(*detected, 0.4, 1e-9);  // 10.1 s + 0.3 s, from 10 s
  SyntheticRun::add(s, 11000, 12000, 100);  // back after a 0.9 s gap
  const auto later = silence_detected_after_s(s, 0.3, at_ms(10000), at_ms(12000));
  ASSERT_TRUE(later);
  EXPECT_NEAR(*later, 0.4, 1e-9);
  // A stream that never stops is never detected.
  std::deque<Clock::time_point> steady;
  SyntheticRun::add(steady, 0, 20000, 100);
  EXPECT_FALSE(silence_detected_after_s(steady, 0.3, at_ms(10000), at_ms(19950)));
}

TEST(FaultMetrics, ReconvergenceIsTheFirstSampleAfterWhichEveryErrorInTheWindowIsBelowTheThreshold) {
  // Arrival order is not time order: sorted (stably) first.
  const std::vector<std::pair<double, double>> errors = {{5.0, 0.5}, {3.0, 2.0}, {4.0, 0.7}, {6.0, 0.2}, {1.0, 0.1}};
  EXPECT_NEAR(*reconverged_after_s(errors, 2.0, INFINITY, 1.0), 2.0, 1e-12);  // from 4.0 s on, from 2.0 s
  EXPECT_NEAR(*reconverged_after_s(errors, 0.5, INFINITY, 1.0), 3.5, 1e-12);  // 1.0 s is good but 3.0 s is not
  EXPECT_NEAR(*reconverged_after_s(errors, 2.0, 5.0, 1.0), 2.0, 1e-12);       // [2, 5): 3 and 4
  EXPECT_FALSE(reconverged_after_s(errors, 2.0, 4.0, 1.0));                   // [2, 4): only the bad 3.0 s
  EXPECT_FALSE(reconverged_after_s({{3.0, 0.5}, {4.0, 1.5}}, 2.0, INFINITY, 1.0));  // the last one is bad
  EXPECT_FALSE(reconverged_after_s({}, 0.0, INFINITY, 1.0));
  EXPECT_FALSE(reconverged_after_s({{1.0, 0.1}}, 2.0, INFINITY, 1.0));  // nothing after the return
}

TEST(FaultMetrics, SigmaBeforeIsTheNewestEstimateUpToTheFaultAndTheMaximumSpansTheOutage) {
  const std::vector<std::pair<double, double>> sigmas = {{1.0, 0.1}, {3.0, 0.3}, {2.0, 0.2}, {4.0, 0.9}, {6.0, 0.4}};
  EXPECT_DOUBLE_EQ(sigma_at(sigmas, 3.5), 0.2);  // the newest to arrive with t ≤ 3.5 s
  EXPECT_DOUBLE_EQ(sigma_at(sigmas, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(sigma_max_between(sigmas, 2.0, 4.0), 0.9);  // both ends included
  EXPECT_DOUBLE_EQ(sigma_max_between(sigmas, 2.0, 3.5), 0.3);
  EXPECT_DOUBLE_EQ(sigma_max_between(sigmas, 5.0, std::nullopt), 0.4);  // not back: to the newest
  EXPECT_TRUE(std::isnan(sigma_max_between(sigmas, 4.5, 5.5)));          // no estimate then
}

TEST(FaultMetrics, AnEstimatorKillIsDetectedByTheWatchdogAndRecoversReconvergesAsConstructed) {
  // Real time at 1×: truth every 0.1 s throughout; estimates until the kill at 30 s (the last at
  // 29.9 s), then from the restarted process (back at 32 s) from 32.5 s on.
  SyntheticRun run;
  SyntheticRun::add(run.truth, 0, 40000, 100);
  SyntheticRun::add(run.estimates, 0, 30000, 100);
  SyntheticRun::add(run.estimates, 32500, 40000, 100);
  SyntheticRun::add(run.sigmas, 0, 30000, 100, [](long) { return 0.2; });
  SyntheticRun::add(run.sigmas, 32500, 40000, 100, [](long t) { return t < 33000 ? 3.0 : 0.4; });
  SyntheticRun::add(run.errors, 0, 30000, 100, [](long) { return 0.5; });
  // After the restart (TRIAD): 20°, 10°, 2°, 0.8° (the first below 1°), 1.2° (not yet for good),
  // then 0.5° from 33.0 s on.
  run.errors.insert(run.errors.end(), {{32.5, 20.0}, {32.6, 10.0}, {32.7, 2.0}, {32.8, 0.8}, {32.9, 1.2}});
  SyntheticRun::add(run.errors, 33000, 40000, 100, [](long) { return 0.5; });

  std::vector<FaultRecord> faults = {injected("crash", messages::FaultKind::kill, "estimator", 30000)};
  FaultMetrics metrics;
  run.now_ms = 30000;
  metrics.start(0, faults[0], run);
  const FaultMeasurement& m = metrics.measurement(0);
  ASSERT_EQ(m.watches.size(), 2u);  // the estimator has no status heartbeat
  EXPECT_EQ(m.watches[0].name, "truth");
  EXPECT_EQ(m.watches[1].name, "estimate");
  EXPECT_NEAR(m.watches[1].bound_s, 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(m.sigma_before_deg, 0.2);

  auto news = poll(metrics, faults, run, 30000, 32000);
  ASSERT_EQ(news.size(), 1u);
  EXPECT_EQ(news[0].first, 30300);  // the first poll past 29.9 s + 0.3 s
  EXPECT_EQ(news[0].second.code, messages::EventCode::detected);
  EXPECT_EQ(news[0].second.text, "fault 'crash' detected after 0.200 s (watchdog: estimate silent for 0.300 s)");
  ASSERT_TRUE(m.detection_s);
  EXPECT_NEAR(*m.detection_s, 0.2, 1e-9);
  EXPECT_FALSE(m.recovery_s);

  faults[0].back_at = at_ms(32000);  // restart_after_s 2
  faults[0].back_sim_s = 32.0;
  news = poll(metrics, faults, run, 32000, 40000);
  ASSERT_EQ(news.size(), 1u);
  // Both streams back and an estimate within 1° after the return: the 0.8° one at 32.8 s.
  EXPECT_EQ(news[0].first, 32800);
  EXPECT_EQ(news[0].second.code, messages::EventCode::recovered);
  EXPECT_EQ(news[0].second.text, "fault 'crash': recovered 2.800 s after the injection");

  const core::Json j = json_of(metrics, faults, run).at("crash");
  EXPECT_EQ(j.at("type").get<std::string>(), "kill");
  EXPECT_TRUE(j.at("injected").get<bool>());
  EXPECT_DOUBLE_EQ(j.at("time_s").get<double>(), 30.0);
  EXPECT_NEAR(j.at("detection_latency_s").get<double>(), 0.2, 1e-9);
  EXPECT_EQ(j.at("detected_by").get<std::string>(), "watchdog: estimate silent for 0.300 s");
  EXPECT_NEAR(j.at("back_after_s").get<double>(), 2.0, 1e-9);  // the outage
  EXPECT_DOUBLE_EQ(j.at("back_sim_s").get<double>(), 32.0);
  EXPECT_NEAR(j.at("recovery_s").get<double>(), 2.8, 1e-9);
  EXPECT_NEAR(j.at("reconverged_sim_s").get<double>(), 1.0, 1e-9);  // 33.0 s − 32.0 s
  EXPECT_DOUBLE_EQ(j.at("attitude_sigma_deg_before").get<double>(), 0.2);
  EXPECT_TRUE(j.at("attitude_sigma_deg_max_during").is_null());  // no estimate while the estimator was down
  EXPECT_FALSE(j.at("service_lost").get<bool>());
}

TEST(FaultMetrics, ASensorsPauseIsDetectedByTheControllersEventAndTheCoastingShowsInSigma) {
  // The estimator coasts through a 5 s pause of the sensors (30-35 s): the estimates keep coming,
  // σ grows by 1°/s from 0.2°, the error by 0.6°/s from 0.3°; after the resume the error is 2°
  // for a second, then 0.5°.
  SyntheticRun run;
  SyntheticRun::add(run.truth, 0, 45000, 100);
  SyntheticRun::add(run.estimates, 0, 45000, 100);
  SyntheticRun::add(run.sigmas, 0, 30000, 100, [](long) { return 0.2; });
  SyntheticRun::add(run.sigmas, 30000, 35001, 100, [](long t) { return 0.2 + static_cast<double>(t - 30000) / 1000.0; });
  SyntheticRun::add(run.sigmas, 35100, 45000, 100, [](long) { return 0.3; });
  SyntheticRun::add(run.errors, 0, 30000, 100, [](long) { return 0.3; });
  SyntheticRun::add(run.errors, 30000, 35001, 100,
                    [](long t) { return 0.3 + 0.6 * static_cast<double>(t - 30000) / 1000.0; });
  SyntheticRun::add(run.errors, 35100, 36000, 100, [](long) { return 2.0; });
  SyntheticRun::add(run.errors, 36000, 45000, 100, [](long) { return 0.5; });
  // An event before the fault is not a sign of it; the controller's safe mode at 30.4 s is.
  run.events = {{at_ms(20000), "controller", messages::EventKind::mode_change, "pointing"},
                {at_ms(30400), "controller", messages::EventKind::mode_change, "safe mode: estimate stale"}};

  std::vector<FaultRecord> faults = {injected("stall", messages::FaultKind::pause, "sensors", 30000)};
  faults[0].spec.duration_s = 5.0;
  FaultMetrics metrics;
  run.now_ms = 30000;
  metrics.start(0, faults[0], run);
  const auto news = poll(metrics, faults, run, 30000, 45000, [&](long t) {
    if (t == 35000) {
      faults[0].back_at = at_ms(35000);  // SIGCONT
      faults[0].back_sim_s = 35.0;
    }
  });
  ASSERT_EQ(news.size(), 2u);
  EXPECT_EQ(news[0].first, 30400);
  EXPECT_EQ(news[0].second.text,
            "fault 'stall' detected after 0.400 s (event from controller: safe mode: estimate stale)");
  // A sensors fault recovers with the first estimate within 1° after the return (36.0 s).
  EXPECT_EQ(news[1].first, 36000);
  EXPECT_EQ(news[1].second.text, "fault 'stall': recovered 6.000 s after the injection");

  const core::Json j = json_of(metrics, faults, run).at("stall");
  EXPECT_DOUBLE_EQ(j.at("duration_s").get<double>(), 5.0);
  EXPECT_NEAR(j.at("detection_latency_s").get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(j.at("back_after_s").get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(j.at("recovery_s").get<double>(), 6.0, 1e-9);
  EXPECT_NEAR(j.at("reconverged_sim_s").get<double>(), 1.0, 1e-9);  // 36.0 s − 35.0 s
  EXPECT_DOUBLE_EQ(j.at("attitude_sigma_deg_before").get<double>(), 0.2);
  EXPECT_NEAR(j.at("attitude_sigma_deg_max_during").get<double>(), 5.2, 1e-9);  // at the resume, 35.0 s
}

TEST(FaultMetrics, TheNextFaultsInjectionEndsTheReconvergenceWindow) {
  // Back at 32 s, good from 33 s, a second fault at 34 s spoils the estimate for the rest of the run.
  SyntheticRun run;
  SyntheticRun::add(run.errors, 32000, 33000, 100, [](long) { return 5.0; });
  SyntheticRun::add(run.errors, 33000, 34000, 100, [](long) { return 0.5; });
  SyntheticRun::add(run.errors, 34000, 40000, 100, [](long) { return 5.0; });
  run.now_ms = 40000;
  std::vector<FaultRecord> faults = {injected("first", messages::FaultKind::kill, "estimator", 30000),
                                     injected("second", messages::FaultKind::kill, "estimator", 34000)};
  faults[0].back_at = at_ms(32000);
  faults[0].back_sim_s = 32.0;
  FaultMetrics metrics;
  const core::Json j = json_of(metrics, faults, run);
  EXPECT_NEAR(j.at("first").at("reconverged_sim_s").get<double>(), 1.0, 1e-9);
  EXPECT_TRUE(j.at("second").at("reconverged_sim_s").is_null());  // never back
  EXPECT_TRUE(j.at("second").at("back_after_s").is_null());
}

TEST(FaultMetrics, APartitionCountsItsStatusWritersLostAndRematchedAndRecoversOnlyOnceTheyAreBack) {
  SyntheticRun run;
  SyntheticRun::add(run.truth, 0, 30000, 100);  // the dynamics and the estimator are not cut off
  SyntheticRun::add(run.estimates, 0, 30000, 100);
  SyntheticRun::add(run.status["controller"], 0, 10000, 1000);  // the cut-off controller's heartbeat
  SyntheticRun::add(run.status["controller"], 18500, 30000, 1000);
  run.stats.writers_alive = 4;
  run.stats.matched_writers = 4;

  std::vector<FaultRecord> faults = {injected("cut", messages::FaultKind::partition, "controller", 10000)};
  FaultMetrics metrics;
  run.now_ms = 10000;
  metrics.start(0, faults[0], run);
  ASSERT_EQ(metrics.measurement(0).watches.size(), 3u);
  EXPECT_EQ(metrics.measurement(0).watches[2].name, "controller status");
  EXPECT_NEAR(metrics.measurement(0).watches[2].bound_s, 3.0, 1e-9);

  const auto news = poll(metrics, faults, run, 10000, 25000, [&](long t) {
    if (t == 12900) {
      run.stats.writers_alive = 3;  // the controller's status writer not alive
    }
    if (t == 15000) {
      run.stats.matched_writers = 3;  // its participant's lease ended
    }
    if (t == 18000) {
      faults[0].back_at = at_ms(18000);  // healed
      faults[0].back_sim_s = 18.0;
    }
    if (t == 18900) {
      run.stats.writers_alive = 4;
      run.stats.matched_writers = 4;
    }
  });
  ASSERT_EQ(news.size(), 3u);
  // The heartbeat's last beat at 9 s + its 3 s bound: detectable from 12 s on.
  EXPECT_EQ(news[0].first, 12100);
  EXPECT_EQ(news[0].second.text, "fault 'cut' detected after 2.000 s (watchdog: controller status silent for 3.000 s)");
  // Flowing streams are not enough: recovery waits for the writers, in the same poll.
  EXPECT_EQ(news[1].first, 18900);
  EXPECT_EQ(news[1].second.text, "fault 'cut': every status writer matched and alive again 0.900 s after the heal");
  EXPECT_EQ(news[2].first, 18900);
  EXPECT_EQ(news[2].second.text, "fault 'cut': recovered 8.900 s after the injection");

  const core::Json j = json_of(metrics, faults, run).at("cut");
  EXPECT_NEAR(j.at("liveliness_lost_after_s").get<double>(), 2.9, 1e-9);
  EXPECT_NEAR(j.at("unmatched_after_s").get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(j.at("rematched_after_heal_s").get<double>(), 0.9, 1e-9);
  EXPECT_NEAR(j.at("back_after_s").get<double>(), 8.0, 1e-9);
  EXPECT_NEAR(j.at("recovery_s").get<double>(), 8.9, 1e-9);
  EXPECT_EQ(j.at("dropped_packets").get<long>(), -1);
}

TEST(FaultMetrics, LostSkippedAndTopicFaultsAreNotTrackedAndSaySoInTheSummary) {
  SyntheticRun run;  // nothing arrives at all: a tracked fault would be "detected" at once
  std::vector<FaultRecord> faults = {injected("gone", messages::FaultKind::kill, "controller", 1000),
                                     injected("wan", messages::FaultKind::loss, "controller", 1000),
                                     injected("late", messages::FaultKind::delay, "sensors", 1000)};
  faults[0].lost = true;
  faults[1].skipped = "no --deployment";
  FaultMetrics metrics;
  run.events = {{at_ms(1500), "controller", messages::EventKind::fault, "anything"}};
  for (std::size_t i = 0; i < faults.size(); ++i) {
    metrics.start(i, faults[i], run);
  }
  EXPECT_TRUE(poll(metrics, faults, run, 1000, 5000).empty());
  const core::Json j = json_of(metrics, faults, run);
  EXPECT_TRUE(j.at("gone").at("service_lost").get<bool>());
  EXPECT_TRUE(j.at("gone").at("detection_latency_s").is_null());
  EXPECT_EQ(j.at("wan").at("skipped").get<std::string>(), "no --deployment");
  EXPECT_FALSE(j.at("wan").contains("detection_latency_s"));  // a skipped fault has no figures
  EXPECT_FALSE(j.at("late").contains("detection_latency_s"));
}

TEST(FaultMetrics, ATopicFaultReportsTheShimsAndTheReceiversCountersFromTheServicesSummaries) {
  // The summaries as the services write them, read back as the launcher reads them.
  services::SummaryEnvelope sensors{.service = "sensors", .ok = true};
  sensors.fault_shim.emplace();
  sensors.fault_shim->faults["2"] = bus::TopicFaultStats{.routed = 100, .delayed = 40};
  services::RecorderSummary recorder;
  recorder.topics["qvsim/measurement/vector"] = services::TopicRecord{.messages = 300, .late = 40};
  services::EstimatorSummary estimator;
  estimator.counters.late_replayed = 40;
  estimator.measurements_missing = 2;
  const ServiceReports reports = parse_service_reports(
      {{"sensors", services::summary_json(sensors, services::to_json(services::SensorsSummary{}))},
       {"recorder", services::summary_json({.service = "recorder", .ok = true}, services::to_json(recorder))},
       {"estimator", services::summary_json({.service = "estimator", .ok = true}, services::to_json(estimator))}});

  std::vector<FaultRecord> faults(2);
  faults[1] = injected("late", messages::FaultKind::delay, "sensors", 12300);
  faults[1].fault_id = 2;
  faults[1].spec.topic = "qvsim/measurement/vector";
  faults[1].spec.delay_s = 0.2;
  faults[1].spec.duration_s = 2.0;
  faults[1].armed = true;
  faults[0].spec.name = "crash";  // not injected yet: its spec only
  faults[0].spec.restart_after_s = 1.0;
  SyntheticRun run;
  const FaultMetrics metrics;
  const core::Json j = json_of(metrics, faults, run, reports);

  const core::Json late = j.at("late");
  EXPECT_EQ(late.at("type").get<std::string>(), "delay");
  EXPECT_EQ(late.at("topic").get<std::string>(), "qvsim/measurement/vector");
  EXPECT_TRUE(late.at("armed").get<bool>());
  EXPECT_DOUBLE_EQ(late.at("delay_s").get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(late.at("time_s").get<double>(), 12.3);
  EXPECT_EQ(late.at("shim").at("delayed").get<int>(), 40);
  EXPECT_EQ(late.at("shim").at("routed").get<int>(), 100);
  EXPECT_EQ(late.at("shim").at("duplicated").get<int>(), 0);
  EXPECT_EQ(late.at("receivers").at("recorder").at("messages").get<int>(), 300);
  EXPECT_EQ(late.at("receivers").at("recorder").at("late").get<int>(), 40);
  EXPECT_EQ(late.at("receivers").at("estimator").at("late_replayed").get<int>(), 40);
  EXPECT_EQ(late.at("receivers").at("estimator").at("measurements_missing").get<int>(), 2);

  const core::Json crash = j.at("crash");
  EXPECT_FALSE(crash.at("injected").get<bool>());
  EXPECT_DOUBLE_EQ(crash.at("restart_after_s").get<double>(), 1.0);
  EXPECT_FALSE(crash.contains("time_s"));
}

TEST(FaultMetrics, AShimThatNeverSawTheFaultAndAMissingSummaryReportNoCounters) {
  std::vector<FaultRecord> faults(1);
  faults[0] = injected("late", messages::FaultKind::delay, "sensors", 1000);
  faults[0].fault_id = 9;
  faults[0].spec.topic = "qvsim/measurement/vector";
  SyntheticRun run;
  const FaultMetrics metrics;
  // No summary at all (the sensors were killed before they wrote one).
  const core::Json none = json_of(metrics, faults, run).at("late");
  EXPECT_TRUE(none.at("shim").empty());
  EXPECT_TRUE(none.at("receivers").at("recorder").empty());
  EXPECT_FALSE(none.at("receivers").contains("estimator"));
}

TEST(FaultMetrics, ATopicFaultsReceiversAreTheServicesThatSubscribeToTheTopic) {
  services::EstimatorSummary estimator;
  estimator.commands_taken = 5;
  estimator.counters.late_replayed = 1;
  const auto summary = [](const char* name, const core::Json& body) {
    return services::summary_json({.service = name, .ok = true}, body);
  };
  const ServiceReports reports = parse_service_reports(
      {{"dynamics", summary("dynamics", services::to_json(services::DynamicsSummary{}))},
       {"sensors", summary("sensors", services::to_json(services::SensorsSummary{}))},
       {"estimator", summary("estimator", services::to_json(estimator))},
       {"controller", summary("controller", services::to_json(services::ControllerSummary{}))},
       {"recorder", summary("recorder", services::to_json(services::RecorderSummary{}))}});
  core::Json last;  // the receivers of the newest call
  const auto receivers = [&](const std::string& target, const std::string& topic) {
    std::vector<FaultRecord> faults(1);
    faults[0] = injected("f", messages::FaultKind::reorder, target, 1000);
    faults[0].fault_id = 1;
    faults[0].spec.topic = topic;
    faults[0].spec.probability = 0.5;
    faults[0].spec.duration_s = 1.0;
    SyntheticRun run;
    const FaultMetrics metrics;
    std::set<std::string> names;
    const core::Json j = json_of(metrics, faults, run, reports);
    for (const auto& [name, counters] : j.at("f").at("receivers").items()) {
      names.insert(name);
    }
    last = j.at("f").at("receivers");
    return names;
  };
  using S = std::set<std::string>;
  EXPECT_EQ(receivers("controller", "qvsim/command"), (S{"recorder", "dynamics", "estimator"}));
  // Each receiver with its counters of that input: the estimator's of the commands (known inputs).
  EXPECT_EQ(last.at("estimator").at("commands_taken"), 5);
  EXPECT_FALSE(last.at("estimator").contains("late_replayed"));
  receivers("sensors", "qvsim/measurement/vector");
  EXPECT_EQ(last.at("estimator").at("late_replayed"), 1);
  EXPECT_EQ(receivers("estimator", "qvsim/estimate"), (S{"recorder", "controller"}));
  EXPECT_EQ(receivers("sensors", "qvsim/measurement/gyro"), (S{"recorder", "estimator"}));
  // The sensors take the state too but count nothing of it; the controller (use_truth) does.
  EXPECT_EQ(receivers("dynamics", "qvsim/state"), (S{"recorder", "controller"}));
  EXPECT_EQ(receivers("dynamics", "qvsim/status"), (S{"recorder"}));  // no service's input
}

}  // namespace
}  // namespace qvsim::launch
