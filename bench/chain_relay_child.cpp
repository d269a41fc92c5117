// One process of the pipeline bench's three-process relay (chain_relay.hpp): the vendor's own
// 3-hop chain with qvsim's topics, types, QoS (the lockstep set) and sample sizes, and no qvsim
// logic: no physics, no estimation, no control law, no barrier bookkeeping.
//
//   head        writes TruthState(k) on qvsim/state, waits for ActuatorCommand(k), writes
//               TruthState(k+1), ...; times each period (steady clock, just before each state write)
//   estimator   every TruthState(k) in → one AttitudeEstimate(k) out (a 6 × 6 covariance, as vi-s)
//   controller  every AttitudeEstimate(k) in → one ActuatorCommand{k, apply k} out (3 wheels)
//   sink        reads (--topics) state and/or estimate, in callbacks that only count: the fan-out
//               of qvsim's run, whose sensors read every state and whose launcher monitor reads
//               every state and estimate, without their work
//
// --mode listener relays inside the bus reader's callback, on the vendor's receive thread (the
// vendor's floor, like ddsperf's listener mode); --mode wait relays from a thread blocked in
// Reader::wait, as the services do. Every writer waits for its reader before its first sample
// (lockstep's rule, docs/dds.md), and lingers until its samples are acknowledged before exit.
//
//   chain_relay_child --role head|estimator|controller --dds fastdds|cyclone --domain N
//                     --periods N --warmup N --mode listener|wait [--out FILE] [--readers N]
//                     [--topics state,estimate] [--qos-set lockstep|realtime] [--qos-file FILE]
// --qos-set: the QoS set of deploy/qos/qvsim_qos.yaml (default lockstep, qvsim's lockstep runs';
// realtime only to see what the lockstep set costs). --qos-file: another table of that format
// (one policy changed at a time: what each costs).
// --readers: how many readers the head's state (the estimator's estimate) waits for (default 1).
// head writes FILE: the N measured periods in ns, one a line, after the warm-up. Exit 0 when
// every period ran, 1 on a timeout (wait mode) or a bus error, 2 on a bad command line, 3 when a
// listener-mode chain stalled (kStalled).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "bus/bus.hpp"
#include "physics/quaternion.hpp"

namespace {

using namespace qvsim;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr milliseconds kMatchBound{10000};  // the demo's lockstep_timeout_s
constexpr milliseconds kPeriodBound{10000};
constexpr double kControlPeriodS = 0.1;  // the demo's; only stamped into sim_time_s
// Exit code of a listener-mode process whose chain stopped: a write inside the vendor's callback
// that blocks for acknowledgements the same (blocked) receive thread would have to take in. Seen
// with a Cyclone controller writing to a Fast DDS reader: 1 of 4 runs stopped after ~1100 periods,
// the write failing after max_blocking_ms. A property of that design, not a bench failure.
constexpr int kStalled = 3;

struct Args final {
  std::string role, mode = "wait", out, topics, qos_file;
  bus::BackendKind backend = bus::BackendKind::cyclone;
  std::uint32_t domain = 0;
  std::uint64_t periods = 0, warmup = 0;
  std::uint32_t readers = 1;
  bus::QosSet qos_set = bus::QosSet::lockstep;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      throw std::invalid_argument(flag + " needs a value");
    }
    const std::string v = argv[++i];
    if (flag == "--role") {
      a.role = v;
    } else if (flag == "--mode") {
      a.mode = v;
    } else if (flag == "--topics") {
      a.topics = v;
    } else if (flag == "--qos-set") {
      if (v != "lockstep" && v != "realtime") {
        throw std::invalid_argument("--qos-set: lockstep or realtime");
      }
      a.qos_set = v == "lockstep" ? bus::QosSet::lockstep : bus::QosSet::realtime;
    } else if (flag == "--qos-file") {
      a.qos_file = v;
    } else if (flag == "--readers") {
      a.readers = static_cast<std::uint32_t>(std::stoul(v));
    } else if (flag == "--out") {
      a.out = v;
    } else if (flag == "--dds") {
      const auto kind = bus::backend_from_name(v);
      if (!kind || *kind == bus::BackendKind::inproc) {
        throw std::invalid_argument("--dds: '" + v + "' is not fastdds or cyclone");
      }
      a.backend = *kind;
    } else if (flag == "--domain") {
      a.domain = static_cast<std::uint32_t>(std::stoul(v));
    } else if (flag == "--periods") {
      a.periods = std::stoull(v);
    } else if (flag == "--warmup") {
      a.warmup = std::stoull(v);
    } else {
      throw std::invalid_argument("unknown flag " + flag);
    }
  }
  if (a.role != "head" && a.role != "estimator" && a.role != "controller" && a.role != "sink") {
    throw std::invalid_argument("--role: head, estimator, controller or sink");
  }
  if (a.mode != "listener" && a.mode != "wait") {
    throw std::invalid_argument("--mode: listener or wait");
  }
  if (a.periods == 0 || (a.role == "head" && a.out.empty())) {
    throw std::invalid_argument("--periods N > 0 (and --out FILE for the head) are required");
  }
  return a;
}

// The samples: valid, and of the demo's sizes (3 wheels, no damper; vi-s's 6 × 6 covariance).
messages::TruthState state_of(std::uint64_t k) {
  messages::TruthState s;
  s.header.tick = k;
  s.header.sim_time_s = static_cast<double>(k) * kControlPeriodS;
  s.q_BN = physics::quat_from_xyzw(0.2, -0.3, 0.4, 0.8426149773176358).normalized();
  s.omega_BN_B = Eigen::Vector3d(0.05, -0.04, 0.03);
  s.h_wheels_B = Eigen::Vector3d(0.1, -0.2, 0.3);
  s.energy_J = 0.0275;
  s.H_N = Eigen::Vector3d(0.5, -0.48, 0.24);
  s.newton_iterations = 3;
  return s;
}

messages::AttitudeEstimate estimate_of(const messages::TruthState& s) {
  messages::AttitudeEstimate e;
  e.header.tick = s.header.tick;
  e.header.sim_time_s = s.header.sim_time_s;
  e.q_BN = s.q_BN;
  e.omega_BN_B = s.omega_BN_B;
  e.covariance = 1e-4 * Eigen::MatrixXd::Identity(6, 6);
  e.is_prediction = true;
  return e;
}

messages::ActuatorCommand command_of(const messages::AttitudeEstimate& e) {
  messages::ActuatorCommand c;
  c.header.tick = e.header.tick;
  c.header.sim_time_s = e.header.sim_time_s;
  c.apply_tick = e.header.tick;
  c.wheel_torques = Eigen::Vector3d(0.01, -0.02, 0.03);
  return c;
}

bus::BusConfig config_of(const Args& a) {
  bus::BusConfig c;
  c.backend = a.backend;
  c.domain_id = a.domain;
  c.service = a.role == "head" ? "dynamics" : a.role;
  c.qos_set = a.qos_set;
  c.qos_file = a.qos_file;
  return c;
}

/// Counts relayed samples; the main thread waits for the last, as long as samples keep coming.
class Progress final {
 public:
  void add() {
    {
      const std::lock_guard lock(m_);
      ++n_;
    }
    cv_.notify_all();
  }
  /// Until n samples (true) or none for `idle` (false): a loaded machine slows a run, a stalled
  /// chain stops it.
  bool wait_for(std::uint64_t n, milliseconds idle) {
    std::unique_lock lock(m_);
    while (n_ < n) {
      const std::uint64_t seen = n_;
      if (!cv_.wait_for(lock, idle, [&] { return n_ != seen; })) {
        return false;
      }
    }
    return true;
  }
  std::uint64_t count() {
    const std::lock_guard lock(m_);
    return n_;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::uint64_t n_ = 0;
};

/// estimator and controller: one sample out per sample in.
template <class In, class Out, class Make>
int relay(const Args& a, Make make) {
  const bus::Bus bus(config_of(a));
  bus::Writer<Out> out = bus.writer<Out>();
  const std::uint32_t readers = std::is_same_v<Out, messages::AttitudeEstimate> ? a.readers : 1;
  const std::uint64_t total = a.warmup + a.periods;
  Progress progress;
  bool ok = false;
  if (a.mode == "listener") {
    // The writer must not be used before it has its reader: samples queue in the reader meanwhile.
    if (!out.wait_for_readers(readers, kMatchBound)) {
      std::fprintf(stderr, "%s: no reader matched\n", a.role.c_str());
      return 1;
    }
    const bus::Reader<In> in = bus.reader<In>(bus::ReaderOptions<In>{[&](const In& s) {
                                                                    out.write(make(s));
                                                                    progress.add();
                                                                  },
                                                                  {}});
    ok = progress.wait_for(total, kPeriodBound);
    if (!ok) {
      std::fprintf(stderr, "%s: relayed %llu of %llu; %llu writes failed\n", a.role.c_str(),
                   static_cast<unsigned long long>(progress.count()), static_cast<unsigned long long>(total),
                   static_cast<unsigned long long>(out.stats().transport_failures));
    }
  } else {
    bus::Reader<In> in = bus.reader<In>();
    if (!out.wait_for_readers(readers, kMatchBound)) {
      std::fprintf(stderr, "%s: no reader matched\n", a.role.c_str());
      return 1;
    }
    std::uint64_t n = 0;
    while (n < total) {
      if (!in.wait(kPeriodBound)) {
        break;
      }
      for (const In& s : in.take()) {
        out.write(make(s));
        ++n;
      }
    }
    ok = n >= total;
  }
  out.wait_acknowledged(milliseconds(2000));
  if (!ok) {
    std::fprintf(stderr, "%s: timed out\n", a.role.c_str());
  }
  return ok ? 0 : (a.mode == "listener" ? kStalled : 1);
}

/// Counts every state (warm-up + periods + 1) and estimate (warm-up + periods) it was told to read.
int sink(const Args& a) {
  const bus::Bus bus(config_of(a));
  const std::uint64_t total = a.warmup + a.periods;
  Progress progress;
  const bool states = a.topics.find("state") != std::string::npos;
  const bool estimates = a.topics.find("estimate") != std::string::npos;
  const auto count = [&progress](const auto&) { progress.add(); };
  std::optional<bus::Reader<messages::TruthState>> state_in;
  std::optional<bus::Reader<messages::AttitudeEstimate>> estimate_in;
  if (states) {
    state_in.emplace(bus.reader<messages::TruthState>({count, {}}));
  }
  if (estimates) {
    estimate_in.emplace(bus.reader<messages::AttitudeEstimate>({count, {}}));
  }
  const std::uint64_t expected = (states ? total + 1 : 0) + (estimates ? total : 0);
  if (expected == 0 || !progress.wait_for(expected, kPeriodBound)) {
    std::fprintf(stderr, "sink: %s (%llu of %llu samples)\n",
                 expected == 0 ? "--topics names neither state nor estimate" : "timed out",
                 static_cast<unsigned long long>(progress.count()), static_cast<unsigned long long>(expected));
    return 1;
  }
  return 0;
}

int head(const Args& a) {
  const bus::Bus bus(config_of(a));
  bus::Writer<messages::TruthState> state_out = bus.writer<messages::TruthState>();
  const std::uint64_t total = a.warmup + a.periods;
  std::vector<Clock::time_point> sent(total + 1);
  bool ok = false;
  if (a.mode == "listener") {
    Progress progress;
    std::atomic<std::uint64_t> k{0};
    const auto reader = bus.reader<messages::ActuatorCommand>(bus::ReaderOptions<messages::ActuatorCommand>{
        [&](const messages::ActuatorCommand& c) {
          if (c.apply_tick != k.load() || k.load() >= total) {
            return;
          }
          const std::uint64_t next = k.load() + 1;
          sent[next] = Clock::now();
          k.store(next);
          state_out.write(state_of(next));
          progress.add();
        },
        {}});
    if (!state_out.wait_for_readers(a.readers, kMatchBound) || !reader.wait_for_writers(1, kMatchBound)) {
      std::fprintf(stderr, "head: not matched\n");
      return 1;
    }
    sent[0] = Clock::now();
    state_out.write(state_of(0));
    ok = progress.wait_for(total, kPeriodBound);
    if (!ok) {
      std::fprintf(stderr, "head: %llu of %llu periods; %llu writes failed\n",
                   static_cast<unsigned long long>(progress.count()), static_cast<unsigned long long>(total),
                   static_cast<unsigned long long>(state_out.stats().transport_failures));
    }
  } else {
    bus::Reader<messages::ActuatorCommand> command_in = bus.reader<messages::ActuatorCommand>();
    if (!state_out.wait_for_readers(a.readers, kMatchBound) || !command_in.wait_for_writers(1, kMatchBound)) {
      std::fprintf(stderr, "head: not matched\n");
      return 1;
    }
    ok = true;
    for (std::uint64_t k = 0; k <= total && ok; ++k) {
      sent[k] = Clock::now();
      state_out.write(state_of(k));
      if (k == total) {
        break;
      }
      bool got = false;
      while (!got) {
        if (!command_in.wait(kPeriodBound)) {
          ok = false;
          break;
        }
        for (const messages::ActuatorCommand& c : command_in.take()) {
          got = got || c.apply_tick == k;
        }
      }
    }
  }
  state_out.wait_acknowledged(milliseconds(2000));
  if (!ok) {
    std::fprintf(stderr, "head: timed out\n");
    return a.mode == "listener" ? kStalled : 1;
  }
  std::ofstream file(a.out);
  for (std::uint64_t k = a.warmup; k < total; ++k) {
    file << std::chrono::duration_cast<std::chrono::nanoseconds>(sent[k + 1] - sent[k]).count() << '\n';
  }
  return file ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    a = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chain_relay_child: %s\n", e.what());
    return 2;
  }
  try {
    if (a.role == "head") {
      return head(a);
    }
    if (a.role == "sink") {
      return sink(a);
    }
    if (a.role == "estimator") {
      return relay<messages::TruthState, messages::AttitudeEstimate>(a, estimate_of);
    }
    return relay<messages::AttitudeEstimate, messages::ActuatorCommand>(a, command_of);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "chain_relay_child %s: %s\n", a.role.c_str(), e.what());
    return 1;
  }
}
