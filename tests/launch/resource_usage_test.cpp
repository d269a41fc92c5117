// The launcher's process sampling (launch/resource_usage.hpp): readings of a real process
// against what the test itself allocated and opened, and the track figures against series whose
// medians are known in closed form.
#include "launch/resource_usage.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::launch {
namespace {

TEST(ReadProcessSample, SeesMemoryTouchedAndDescriptorsOpened) {
  const std::optional<ProcessSample> before = read_process_sample(::getpid());
  ASSERT_TRUE(before);
  EXPECT_GT(before->rss_kb, 0u);
  EXPECT_GE(before->fds, 3u);  // stdin, stdout, stderr at least

  constexpr std::size_t kBytes = 64u << 20;
  const std::unique_ptr<char[]> block(new char[kBytes]);
  std::memset(block.get(), 1, kBytes);  // touched: resident
  std::vector<int> fds;
  for (int i = 0; i < 10; ++i) {
    fds.push_back(::open("/dev/null", O_RDONLY | O_CLOEXEC));
    ASSERT_GE(fds.back(), 0);
  }
  const std::optional<ProcessSample> after = read_process_sample(::getpid());
  ASSERT_TRUE(after);
  EXPECT_GE(after->rss_kb, before->rss_kb + (kBytes >> 10) * 9 / 10);
  EXPECT_EQ(after->fds, before->fds + 10);
  for (const int fd : fds) {
    ::close(fd);
  }
  volatile char sink = block[kBytes - 1];  // keeps the block alive up to the second reading
  (void)sink;
}

TEST(ReadProcessSample, NothingForAnEndedProcess) {
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_FALSE(read_process_sample(child));
}

ProcessSample at(double t_s, std::uint64_t rss_kb, std::uint32_t fds = 8) { return ProcessSample{t_s, rss_kb, fds}; }

TEST(ResourceTrack, LinearGrowthGivesTheWindowMedians) {
  // rss(t) = 1000 + 10 t kB sampled at t = 0..100 s: the median over [20, 30] is rss(25) = 1250,
  // over [90, 100] rss(95) = 1950: growth 56 %.
  ResourceTrack track;
  for (int t = 0; t <= 100; ++t) {
    track.add(at(t, 1000 + 10 * static_cast<std::uint64_t>(t), 5 + static_cast<std::uint32_t>(t / 10)));
  }
  const TrackFigures f = track.figures();
  EXPECT_TRUE(f.verdict);
  EXPECT_EQ(f.samples, 101u);
  EXPECT_DOUBLE_EQ(f.life_s, 100.0);
  EXPECT_EQ(f.rss_kb_warm, 1250u);
  EXPECT_EQ(f.rss_kb_final, 1950u);
  EXPECT_EQ(f.rss_kb_peak, 2000u);
  EXPECT_NEAR(f.rss_growth_pct, 56.0, 1e-12);
  EXPECT_EQ(f.fds_warm, 7u);   // t = 25 → 5 + 2
  EXPECT_EQ(f.fds_final, 14u);  // t = 95 → 5 + 9
}

TEST(ResourceTrack, OneSpikeMovesThePeakButNotTheGrowth) {
  ResourceTrack track;
  for (int t = 0; t <= 60; ++t) {
    track.add(at(t, t == 58 ? 9000 : 4000));
  }
  const TrackFigures f = track.figures();
  EXPECT_EQ(f.rss_kb_peak, 9000u);
  EXPECT_EQ(f.rss_kb_final, 4000u);
  EXPECT_DOUBLE_EQ(f.rss_growth_pct, 0.0);
}

TEST(ResourceTrack, ShortLivesGetNoVerdict) {
  ResourceTrack few;
  for (int t = 0; t < 5; ++t) {
    few.add(at(3.0 * t, 100));  // 12 s but 5 samples
  }
  EXPECT_FALSE(few.figures().verdict);
  ResourceTrack brief;
  for (int t = 0; t < 50; ++t) {
    brief.add(at(0.1 * t, 100));  // 50 samples in 4.9 s
  }
  EXPECT_FALSE(brief.figures().verdict);
  EXPECT_FALSE(ResourceTrack{}.figures().verdict);
}

TEST(ResourceTrack, ALongRunIsThinnedToEvenlySpacedSamples) {
  // 10 000 samples (≈ 2.8 h at 1 Hz) of the linear series: at most kMaxSamples are kept, at a
  // constant spacing, and the medians stay those of the full series to within one spacing.
  ResourceTrack track;
  constexpr int kN = 10000;
  for (int t = 0; t < kN; ++t) {
    track.add(at(t, 1000 + static_cast<std::uint64_t>(t)));
  }
  const TrackFigures f = track.figures();
  EXPECT_LE(f.samples, ResourceTrack::kMaxSamples);
  EXPECT_GE(f.samples, ResourceTrack::kMaxSamples / 2);
  EXPECT_DOUBLE_EQ(f.life_s, kN - 1.0);
  const double spacing = (kN - 1.0) / static_cast<double>(f.samples - 1);
  EXPECT_NEAR(static_cast<double>(f.rss_kb_warm), 1000 + 0.25 * (kN - 1), spacing);
  EXPECT_NEAR(static_cast<double>(f.rss_kb_final), 1000 + 0.95 * (kN - 1), spacing);
  EXPECT_EQ(f.rss_kb_peak, 1000u + kN - 1);
}

TEST(ResourceMonitor, ANewPidIsANewProcessOfTheService) {
  ResourceMonitor monitor;
  const auto t0 = ResourceMonitor::Clock::now();
  monitor.sample("dynamics", ::getpid(), t0);
  monitor.sample("dynamics", ::getpid(), t0 + std::chrono::seconds(2));
  ASSERT_TRUE(monitor.newest("dynamics"));
  EXPECT_EQ(monitor.newest("dynamics")->samples, 2u);
  EXPECT_DOUBLE_EQ(monitor.newest("dynamics")->life_s, 2.0);

  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::pause();
    ::_exit(0);
  }
  monitor.sample("dynamics", child, t0 + std::chrono::seconds(3));
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_EQ(monitor.newest("dynamics")->samples, 1u);
  EXPECT_DOUBLE_EQ(monitor.newest("dynamics")->life_s, 0.0);
  EXPECT_FALSE(monitor.newest("sensors"));
  const std::string json = monitor.to_json().dump();
  EXPECT_NE(json.find("\"dynamics\":{\"processes\":2"), std::string::npos) << json;
}

TEST(ResourceMonitor, AProcessNeverSampledIsSaidSoNotReportedAsZeros) {
  // A child that has exited and been reaped before the monitor's first look at it.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::_exit(0);
  }
  ::waitpid(child, nullptr, 0);
  ResourceMonitor monitor;
  monitor.sample("controller", child, ResourceMonitor::Clock::now());
  monitor.sample("dynamics", ::getpid(), ResourceMonitor::Clock::now());
  const std::string json = monitor.to_json().dump();
  EXPECT_NE(json.find("\"controller\":{\"processes\":1,\"sampled\":false}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"dynamics\":{\"processes\":1,\"sampled\":true,\"life_s\""), std::string::npos) << json;
}

}  // namespace
}  // namespace qvsim::launch
