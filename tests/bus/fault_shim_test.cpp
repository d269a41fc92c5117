// The publish-path fault shim (bus/fault_shim.hpp) through Writer<T>::write on the in-process
// bus, observed by a reader on another participant: what arrives, in which order, when. The
// references are the receiver's own view (seq numbers and arrival times) and the binomial law
// of the drop/duplicate decisions, not the shim's counters alone.
#include "bus/fault_shim.hpp"

#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bus/bus.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using namespace std::chrono_literals;
using messages::FaultKind;
using messages::VectorMeasurement;
using Clock = std::chrono::steady_clock;

BusConfig inproc(std::uint32_t domain, std::string service) {
  BusConfig config;
  config.backend = BackendKind::inproc;
  config.domain_id = domain;
  config.service = std::move(service);
  return config;
}

struct Arrival {
  std::uint64_t seq;
  std::uint64_t tick;
  Clock::time_point at;
};

/// A writer bus and a receiving bus on one in-process domain; every arrival is logged.
class Link {
 public:
  explicit Link(std::uint32_t domain)
      : out_(inproc(domain, "sensors")),
        in_(inproc(domain, "estimator")),
        reader_(in_.reader<VectorMeasurement>({.on_sample = [this](const VectorMeasurement& m) {
          const std::lock_guard lock(mutex_);
          arrivals_.push_back({m.header.seq, m.header.tick, Clock::now()});
        }})),
        writer_(out_.writer<VectorMeasurement>()) {}

  /// Writes ticks first .. first + n - 1 (one sample each).
  void write(std::uint64_t first, std::uint64_t n) {
    for (std::uint64_t k = first; k < first + n; ++k) {
      VectorMeasurement m = testing::valid_sample<VectorMeasurement>(1);
      m.header.tick = k;
      m.header.sim_time_s = 0.01 * static_cast<double>(k);
      ASSERT_TRUE(writer_.write(m));
    }
  }
  std::vector<Arrival> arrivals() const {
    const std::lock_guard lock(mutex_);
    return arrivals_;
  }
  /// Every arrival, once there are at least n or `by` has passed.
  std::vector<Arrival> arrivals_by(std::size_t n, Clock::time_point by) const {
    for (;; std::this_thread::sleep_for(1ms)) {
      std::vector<Arrival> a = arrivals();
      if (a.size() >= n || Clock::now() >= by) {
        return a;
      }
    }
  }
  FaultShim& shim() { return out_.faults(); }

 private:
  Bus out_;
  Bus in_;
  mutable std::mutex mutex_;
  std::vector<Arrival> arrivals_;
  Reader<VectorMeasurement> reader_;
  Writer<VectorMeasurement> writer_;
};

TopicFault fault(FaultKind kind, double magnitude, std::uint64_t seed = 7) {
  TopicFault f;
  f.kind = kind;
  f.magnitude = magnitude;
  f.seed = seed;
  return f;
}

std::set<std::uint64_t> seqs(const std::vector<Arrival>& a) {
  std::set<std::uint64_t> out;
  for (const Arrival& x : a) {
    out.insert(x.seq);
  }
  return out;
}

TEST(FaultShim, WithoutAFaultEverySampleArrivesInOrder) {
  Link link(182);
  EXPECT_FALSE(link.shim().engaged(TopicId::vector_measurement));
  link.write(1, 50);
  const auto a = link.arrivals();
  ASSERT_EQ(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seq, i + 1);
  }
}

TEST(FaultShim, DropLeavesSeqGapsAtTheGivenRateAndIsReproducible) {
  constexpr std::uint64_t kN = 4000;
  constexpr double kP = 0.3;
  Link link(183);
  link.shim().set(TopicId::vector_measurement, fault(FaultKind::drop, kP));
  EXPECT_TRUE(link.shim().engaged(TopicId::vector_measurement));
  EXPECT_FALSE(link.shim().engaged(TopicId::state));
  link.write(1, kN);
  const auto got = seqs(link.arrivals());
  const double missing = static_cast<double>(kN - got.size());
  // Binomial(N, p): within 5 standard deviations.
  EXPECT_NEAR(missing, kN * kP, 5.0 * std::sqrt(kN * kP * (1 - kP)));
  EXPECT_EQ(link.shim().stats(TopicId::vector_measurement).dropped, kN - got.size());
  EXPECT_EQ(*got.rbegin(), kN) << "the writer's seq advances over dropped samples";

  // The same seed drops the same samples; another seed others.
  Link again(184);
  again.shim().set(TopicId::vector_measurement, fault(FaultKind::drop, kP));
  again.write(1, kN);
  EXPECT_EQ(seqs(again.arrivals()), got);
  Link other(185);
  other.shim().set(TopicId::vector_measurement, fault(FaultKind::drop, kP, 8));
  other.write(1, kN);
  EXPECT_NE(seqs(other.arrivals()), got);
}

TEST(FaultShim, DuplicateSendsTheSameSampleTwice) {
  constexpr std::uint64_t kN = 2000;
  constexpr double kP = 0.5;
  Link link(182);
  link.shim().set(TopicId::vector_measurement, fault(FaultKind::duplicate, kP));
  link.write(1, kN);
  const auto a = link.arrivals();
  std::uint64_t repeats = 0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    repeats += a[i].seq == a[i - 1].seq ? 1 : 0;
  }
  EXPECT_EQ(seqs(a).size(), kN);
  EXPECT_EQ(a.size(), kN + repeats);
  EXPECT_NEAR(static_cast<double>(repeats), kN * kP, 5.0 * std::sqrt(kN * kP * (1 - kP)));
}

TEST(FaultShim, ReorderSwapsAHeldSampleBehindTheNextAndLosesNothing) {
  constexpr std::uint64_t kN = 1000;
  Link link(183);
  link.shim().set(TopicId::vector_measurement, fault(FaultKind::reorder, 0.5));
  link.write(1, kN);
  link.shim().clear(TopicId::vector_measurement);  // sends a sample still held
  const auto a = link.arrivals();
  ASSERT_EQ(a.size(), kN);
  EXPECT_EQ(seqs(a).size(), kN);
  std::uint64_t out_of_order = 0;
  std::uint64_t max_seq = 0;
  for (const Arrival& x : a) {
    out_of_order += x.seq < max_seq ? 1 : 0;
    max_seq = std::max(max_seq, x.seq);
  }
  EXPECT_EQ(out_of_order, link.shim().stats(TopicId::vector_measurement).reordered);
  // Held with p = 0.5, and a held sample lets the next one pass: a fraction p / (1 + p) = 1/3.
  EXPECT_NEAR(static_cast<double>(out_of_order), kN / 3.0, 5.0 * std::sqrt(kN * 0.25));
}

TEST(FaultShim, AHeldSampleIsSentWhenNoLaterOneComes) {
  Link link(184);
  link.shim().set(TopicId::vector_measurement, fault(FaultKind::reorder, 1.0));
  const Clock::time_point t0 = Clock::now();
  link.write(1, 1);
  // Not before the hold (a bound no load can break), and at all: within a generous 5 s, as a
  // loaded machine may run the shim's timer late.
  const auto a = link.arrivals_by(1, t0 + 5s);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_GE(a[0].at - t0, FaultShim::kReorderHold);
}

TEST(FaultShim, DelayHoldsEachSampleForTheGivenWallTimeAndKeepsItsStamp) {
  Link link(185);
  link.shim().set(TopicId::vector_measurement, fault(FaultKind::delay, 0.2));
  const Clock::time_point t0 = Clock::now();
  link.write(1, 5);
  // None before its 200 ms (a bound no load can break), and all of them within a generous 5 s,
  // as a loaded machine may run the shim's timer late.
  const auto a = link.arrivals_by(5, t0 + 5s);
  ASSERT_EQ(a.size(), 5u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seq, i + 1) << "a constant delay keeps the order";
    EXPECT_GE(a[i].at - t0, 200ms);
  }
}

TEST(FaultShim, AWindowOfTicksIsHitExactlyAndAnnounced) {
  Link link(186);
  TopicFault f = fault(FaultKind::drop, 1.0);
  f.start_tick = 10;
  f.duration_ticks = 5;
  f.fault_id = 42;
  link.shim().set(TopicId::vector_measurement, f);
  link.write(1, 30);
  std::set<std::uint64_t> ticks;
  for (const Arrival& x : link.arrivals()) {
    ticks.insert(x.tick);
  }
  for (std::uint64_t k = 1; k <= 30; ++k) {
    EXPECT_EQ(ticks.contains(k), k < 10 || k >= 15) << "tick " << k;
  }
  EXPECT_FALSE(link.shim().engaged(TopicId::vector_measurement)) << "the window has passed";
  const auto t = link.shim().take_transitions();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].what, FaultTransition::What::activated);
  EXPECT_EQ(t[0].tick, 10u);
  EXPECT_EQ(t[0].fault.fault_id, 42u);
  EXPECT_EQ(t[1].what, FaultTransition::What::expired);
  EXPECT_EQ(t[1].tick, 15u);
}

TEST(FaultShim, FaultsOfOneTopicKeepTheirOwnWindowsAndCounts) {
  Link link(188);
  TopicFault drop = fault(FaultKind::drop, 1.0);
  drop.start_tick = 20;
  drop.duration_ticks = 5;
  drop.fault_id = 2;
  TopicFault dup = fault(FaultKind::duplicate, 1.0);
  dup.start_tick = 5;
  dup.duration_ticks = 5;
  dup.fault_id = 1;
  link.shim().set(TopicId::vector_measurement, drop);  // the later window set first
  link.shim().set(TopicId::vector_measurement, dup);
  EXPECT_EQ(link.shim().faults(TopicId::vector_measurement).size(), 2u);
  link.write(1, 30);
  std::map<std::uint64_t, int> copies;
  for (const Arrival& x : link.arrivals()) {
    ++copies[x.tick];
  }
  for (std::uint64_t k = 1; k <= 30; ++k) {
    const int expected = k >= 5 && k < 10 ? 2 : k >= 20 && k < 25 ? 0 : 1;
    EXPECT_EQ(copies[k], expected) << "tick " << k;
  }
  EXPECT_EQ(link.shim().fault_stats(1).duplicated, 5u);
  EXPECT_EQ(link.shim().fault_stats(1).dropped, 0u);
  EXPECT_EQ(link.shim().fault_stats(2).dropped, 5u);
  EXPECT_EQ(link.shim().stats(TopicId::vector_measurement).dropped, 5u);
  EXPECT_TRUE(link.shim().faults(TopicId::vector_measurement).empty());
  // A fault set again under its id replaces the old one.
  link.shim().set(TopicId::vector_measurement, drop);
  link.shim().set(TopicId::vector_measurement, drop);
  EXPECT_EQ(link.shim().faults(TopicId::vector_measurement).size(), 1u);
  EXPECT_TRUE(link.shim().clear(TopicId::vector_measurement, 2));
  EXPECT_FALSE(link.shim().engaged(TopicId::vector_measurement));
}

TEST(FaultShim, StartTickZeroStartsAtTheFirstSampleAfterTheFaultIsSet) {
  Link link(187);
  link.write(100, 10);
  TopicFault f = fault(FaultKind::drop, 1.0);
  f.duration_ticks = 3;
  link.shim().set(TopicId::vector_measurement, f);
  link.write(110, 10);
  std::set<std::uint64_t> ticks;
  for (const Arrival& x : link.arrivals()) {
    ticks.insert(x.tick);
  }
  EXPECT_EQ(ticks.size(), 17u);
  EXPECT_FALSE(ticks.contains(110));
  EXPECT_FALSE(ticks.contains(112));
  EXPECT_TRUE(ticks.contains(113));
}

TEST(FaultShim, RefusesWhatIsNotATopicFault) {
  FaultShim shim;
  EXPECT_THROW(shim.set(TopicId::state, fault(FaultKind::kill, 0.0)), std::invalid_argument);
  EXPECT_THROW(shim.set(TopicId::state, fault(FaultKind::drop, 1.5)), std::invalid_argument);
  EXPECT_THROW(shim.set(TopicId::state, fault(FaultKind::delay, messages::kMaxFaultDelay_s + 1)), std::invalid_argument);
  EXPECT_FALSE(shim.engaged(TopicId::state));
  EXPECT_FALSE(shim.clear(TopicId::state));
}

}  // namespace
}  // namespace qvsim::bus
