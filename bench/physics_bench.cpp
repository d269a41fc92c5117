// Physics benchmarks (Google Benchmark): ns per step of the variational integrator and its
// baselines, heap allocations per step, ratios to RK4 measured in the same process, and a
// work–precision table on the free body. docs/performance.md records the figures and how to read
// them.
//
//   build/bin/physics_bench            full run (~2 min on the 2-core dev machine)
//   build/bin/physics_bench --quick    smoke run (or QVSIM_BENCH_QUICK=1): 1 repetition, short spans
//   build/bin/physics_bench --no-work-precision   the per-step benchmarks only
// Google Benchmark flags pass through (e.g. --benchmark_filter=vi); the defaults set here are
// 7 randomly interleaved repetitions (medians reported), so that slow phases of a shared machine
// hit every benchmark alike instead of one of them.
//
// Exit status: 1 if any step allocated on the heap or a benchmark failed. Missed timing targets
// are printed as MISS but do not fail the run: timings on 2 shared cores are noisy.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <new>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "physics/dormand_prince_integrator.hpp"
#include "physics/midpoint_integrator.hpp"
#include "physics/rk4_integrator.hpp"
#include "physics/variational_integrator.hpp"

// ---------------------------------------------------------------------------------------------
// Heap allocation counter: every global operator new of this program counts. The benchmarks read
// it around their timed loops, so only allocations made while stepping are attributed to a step.
namespace {
std::atomic<long long> g_heap_allocations{0};

void* counted_malloc(std::size_t size) {
  g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}

void* counted_aligned_malloc(std::size_t size, std::align_val_t alignment) {
  g_heap_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(alignment);
  const std::size_t rounded = std::max(a, (size + a - 1) / a * a);  // aligned_alloc wants a multiple
  if (void* p = std::aligned_alloc(a, rounded)) {
    return p;
  }
  throw std::bad_alloc();
}
}  // namespace

// The nothrow forms of libstdc++ call these, so they count too.
void* operator new(std::size_t size) { return counted_malloc(size); }
void* operator new[](std::size_t size) { return counted_malloc(size); }
void* operator new(std::size_t size, std::align_val_t a) { return counted_aligned_malloc(size, a); }
void* operator new[](std::size_t size, std::align_val_t a) { return counted_aligned_malloc(size, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace {

using namespace qvsim::physics;
using std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Test problems (vi_spec §10): I = diag(1,2,3), ω₀ = [π/4, −π/5, π/6], q₀ = identity.

SpacecraftModel free_body() {
  SpacecraftModel m;
  m.inertia_B = Vector3d(1.0, 2.0, 3.0).asDiagonal();
  return m;
}

SpacecraftModel gyrostat_constant_rotor() {
  SpacecraftModel m = free_body();
  m.rotor_momentum_B = Signal3::constant(Vector3d(0.1, -0.2, 0.3));
  return m;
}

// vi_spec §10.2: ρ(t) = [0.1,−0.2,0.3] + [0.2,0.1,−0.15] sin 0.5t, τ(t) = 0.1[cos 0.5t, sin 0.3t, −cos 0.7t].
SpacecraftModel gyrostat_forced() {
  SpacecraftModel m = gyrostat_constant_rotor();
  m.rotor_momentum_B.amplitude = Vector3d(0.2, 0.1, -0.15);
  m.rotor_momentum_B.angular_frequency = Vector3d(0.5, 0.5, 0.5);
  m.torque_ext_B.amplitude = Vector3d(0.1, 0.1, -0.1);
  m.torque_ext_B.angular_frequency = Vector3d(0.5, 0.3, 0.7);
  m.torque_ext_B.phase = Vector3d(0.5 * pi, 0.0, 0.5 * pi);  // cos x = sin(x + π/2)
  return m;
}

// vi_spec §10.4 with C = 1: I_D = 0.2, damper co-rotating at the start.
SpacecraftModel damped_body() {
  SpacecraftModel m = free_body();
  m.damper = KaneDamper{.inertia_kg_m2 = 0.2, .damping_N_m_s = 1.0};
  return m;
}

AttitudeState initial_state() {
  AttitudeState s;
  s.omega_BN_B = Vector3d(pi / 4.0, -pi / 5.0, pi / 6.0);
  s.omega_DN_B = s.omega_BN_B;  // ignored without a damper
  return s;
}

template <class Integrator, class... Options>
Integrator started(const SpacecraftModel& model, Options... options) {
  Integrator integrator(model, options...);
  integrator.reset(initial_state());
  return integrator;
}

double relative_energy_error(const Propagator& p, double e0) { return std::abs(p.energy() - e0) / e0; }

// ---------------------------------------------------------------------------------------------
// Per-step benchmarks. Each advances one persistent integrator: the state carries on from one
// iteration (and one Google Benchmark run) to the next, so warm starts are what a long simulation
// sees. The state is reset to the initial state once per `cycle_s` of simulated time: 2·10⁴ s for
// the conservative problems (the spec's 10⁵-step run; this keeps RK4's slow energy loss from
// changing the problem over 10⁸ steps), 300 s for the damper, which otherwise settles into a pure
// spin and trivial Newton solves (measured: 2.9 iterations per step over the first 150 s, ≤ 1 from
// ~750 s on); the spec's damper run is 300 s.

constexpr double kStep = 0.2;
constexpr double kConservativeCycle = 2.0e4;
constexpr double kDamperCycle = 300.0;

template <class Integrator>
struct Persistent final {
  Integrator integrator;
  long step_in_cycle = 0;
};

template <class Integrator>
void step_loop(benchmark::State& bench, Persistent<Integrator>& p, double h, double cycle_s) {
  Integrator& integrator = p.integrator;
  long& step_in_cycle = p.step_in_cycle;
  const long cycle_steps = std::lround(cycle_s / h);
  long newton_iterations = 0;
  long rhs_evaluations = 0;
  long substeps = 0;
  const AttitudeState x0 = initial_state();
  const long long allocations_before = g_heap_allocations.load(std::memory_order_relaxed);
  for (auto _ : bench) {
    const StepReport r = integrator.advance(h);
    newton_iterations += r.newton_iterations;
    rhs_evaluations += r.rhs_evaluations;
    substeps += r.substeps;
    if (++step_in_cycle >= cycle_steps) {
      integrator.reset(x0);
      step_in_cycle = 0;
    }
  }
  const long long allocations = g_heap_allocations.load(std::memory_order_relaxed) - allocations_before;
  const auto steps = static_cast<double>(bench.iterations());
  bench.counters["allocs_per_step"] = static_cast<double>(allocations) / steps;
  bench.counters["newton_per_step"] = static_cast<double>(newton_iterations) / steps;
  bench.counters["rhs_per_step"] = static_cast<double>(rhs_evaluations) / steps;
  bench.counters["substeps_per_step"] = static_cast<double>(substeps) / steps;
}

// RK45 is adaptive and, at loose tolerances, diverges on long spans (vi_spec §10.3): one
// iteration integrates the free body over a fixed span from the initial state.
constexpr double kRk45Span = 100.0;

void rk45_span(benchmark::State& bench, double rel_tol, double abs_tol) {
  DormandPrinceOptions options;
  options.relative_tolerance = rel_tol;
  options.absolute_tolerance = abs_tol;
  DormandPrinceIntegrator rk45(free_body(), options);
  const AttitudeState x0 = initial_state();
  long steps = 0;
  long rhs = 0;
  const long long allocations_before = g_heap_allocations.load(std::memory_order_relaxed);
  for (auto _ : bench) {
    rk45.reset(x0);
    rk45.advance(kRk45Span);
    steps += rk45.accepted_steps() + rk45.rejected_steps();
    rhs += rk45.rhs_evaluations();
  }
  const long long allocations = g_heap_allocations.load(std::memory_order_relaxed) - allocations_before;
  const auto n = static_cast<double>(bench.iterations());
  bench.counters["allocs_per_step"] = static_cast<double>(allocations) / static_cast<double>(steps);
  bench.counters["steps_per_span"] = static_cast<double>(steps) / n;
  bench.counters["rhs_per_span"] = static_cast<double>(rhs) / n;
}

// Names used by the summary below; registration order = table order.
struct StepCase {
  const char* name;
  void (*run)(benchmark::State&);
};

const StepCase kStepCases[] = {
    {"vi/rigid/h=0.2",
     [](benchmark::State& b) {
       static Persistent<VariationalIntegrator> p{started<VariationalIntegrator>(free_body())};
       step_loop(b, p, kStep, kConservativeCycle);
     }},
    {"vi/gyrostat_const_rho/h=0.2",
     [](benchmark::State& b) {
       static Persistent<VariationalIntegrator> p{started<VariationalIntegrator>(gyrostat_constant_rotor())};
       step_loop(b, p, kStep, kConservativeCycle);
     }},
    {"vi/gyrostat_rho(t)_tau(t)/h=0.2",
     [](benchmark::State& b) {
       static Persistent<VariationalIntegrator> p{started<VariationalIntegrator>(gyrostat_forced())};
       step_loop(b, p, kStep, kConservativeCycle);
     }},
    {"vi/damper_C=1/h=0.2",
     [](benchmark::State& b) {
       static Persistent<VariationalIntegrator> p{started<VariationalIntegrator>(damped_body())};
       step_loop(b, p, kStep, kDamperCycle);
     }},
    {"vi/damper_C=1/h=0.3",
     [](benchmark::State& b) {
       static Persistent<VariationalIntegrator> p{started<VariationalIntegrator>(damped_body())};
       step_loop(b, p, 0.3, kDamperCycle);
     }},
    {"rk4/rigid/h=0.2",
     [](benchmark::State& b) {
       static Persistent<Rk4Integrator> p{started<Rk4Integrator>(free_body())};
       step_loop(b, p, kStep, kConservativeCycle);
     }},
    {"rk4/gyrostat_rho(t)_tau(t)/h=0.2",
     [](benchmark::State& b) {
       static Persistent<Rk4Integrator> p{started<Rk4Integrator>(gyrostat_forced())};
       step_loop(b, p, kStep, kConservativeCycle);
     }},
    {"rk4/damper_C=1/h=0.2",
     [](benchmark::State& b) {
       static Persistent<Rk4Integrator> p{started<Rk4Integrator>(damped_body())};
       step_loop(b, p, kStep, kDamperCycle);
     }},
    {"midpoint/rigid/h=0.2",
     [](benchmark::State& b) {
       static Persistent<MidpointIntegrator> p{started<MidpointIntegrator>(free_body())};
       step_loop(b, p, kStep, kConservativeCycle);
     }},
    {"midpoint/damper_C=1/h=0.2",
     [](benchmark::State& b) {
       static Persistent<MidpointIntegrator> p{started<MidpointIntegrator>(damped_body())};
       step_loop(b, p, kStep, kDamperCycle);
     }},
};

struct Rk45Case {
  const char* name;
  double rel_tol;
  double abs_tol;
};

const Rk45Case kRk45Cases[] = {
    {"rk45/rigid/100s/rtol=1e-3,atol=1e-6", 1e-3, 1e-6},  // ode45's defaults
    {"rk45/rigid/100s/rtol=1e-6,atol=1e-9", 1e-6, 1e-9},
    {"rk45/rigid/100s/rtol=1e-9,atol=1e-12", 1e-9, 1e-12},
};

// ---------------------------------------------------------------------------------------------
// A console reporter that also keeps every repetition, for medians and ratios after the run. It
// prints only the aggregates when there are repetitions.

struct Sample {
  double cpu_ns = 0.0;
  double real_ns = 0.0;
  std::map<std::string, double> counters;
};

double to_ns(benchmark::TimeUnit unit) {
  switch (unit) {
    case benchmark::kNanosecond:
      return 1.0;
    case benchmark::kMicrosecond:
      return 1e3;
    case benchmark::kMillisecond:
      return 1e6;
    case benchmark::kSecond:
      return 1e9;
  }
  return 1.0;
}

class CapturingReporter final : public benchmark::ConsoleReporter {
 public:
  CapturingReporter() : ConsoleReporter(OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> shown;
    for (const Run& r : runs) {
      const std::string name = r.run_name.function_name;
      if (r.error_occurred) {
        errors_.push_back(name + ": " + r.error_message);
      } else if (r.run_type == Run::RT_Iteration) {
        Sample s;
        s.cpu_ns = r.GetAdjustedCPUTime() * to_ns(r.time_unit);
        s.real_ns = r.GetAdjustedRealTime() * to_ns(r.time_unit);
        for (const auto& [key, counter] : r.counters) {
          s.counters[key] = counter.value;
        }
        samples_[name].push_back(s);
      }
      if (r.error_occurred || r.run_type == Run::RT_Aggregate || r.repetitions <= 1) {
        if (r.run_type != Run::RT_Aggregate || r.aggregate_name == "median" || r.aggregate_name == "cv") {
          shown.push_back(r);
        }
      }
    }
    ConsoleReporter::ReportRuns(shown);
  }

  const std::map<std::string, std::vector<Sample>>& samples() const { return samples_; }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  std::map<std::string, std::vector<Sample>> samples_;
  std::vector<std::string> errors_;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Measured {
  double cpu_ns = 0.0;   // median over repetitions, per iteration
  double real_ns = 0.0;
  double max_allocs_per_step = 0.0;
  double newton_per_step = 0.0;
  double min_ns = 0.0;
  double max_ns = 0.0;
};

std::optional<Measured> measured(const CapturingReporter& rep, const std::string& name) {
  const auto it = rep.samples().find(name);
  if (it == rep.samples().end() || it->second.empty()) {
    return std::nullopt;
  }
  Measured m;
  std::vector<double> cpu, real, newton;
  for (const Sample& s : it->second) {
    cpu.push_back(s.cpu_ns);
    real.push_back(s.real_ns);
    m.max_allocs_per_step = std::max(m.max_allocs_per_step, s.counters.count("allocs_per_step") ? s.counters.at("allocs_per_step") : 0.0);
    if (s.counters.count("newton_per_step")) {
      newton.push_back(s.counters.at("newton_per_step"));
    }
  }
  m.cpu_ns = median(cpu);
  m.real_ns = median(real);
  m.min_ns = *std::min_element(cpu.begin(), cpu.end());
  m.max_ns = *std::max_element(cpu.begin(), cpu.end());
  m.newton_per_step = newton.empty() ? 0.0 : median(newton);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Summary: per-step figures, ratios to RK4 from the same process, and the targets of the issue.

bool print_summary(const CapturingReporter& rep) {
  std::printf("\n=== Per-step cost (median CPU time of the repetitions; min..max in brackets) ===\n");
  std::printf("%-40s %10s %22s %10s %8s %8s\n", "benchmark", "ns/step", "[min..max]", "real ns", "Newton", "allocs");
  bool allocation_free = true;
  for (const StepCase& c : kStepCases) {
    if (const auto m = measured(rep, c.name)) {
      std::printf("%-40s %10.1f [%9.1f..%9.1f] %10.1f %8.3f %8.3g\n", c.name, m->cpu_ns, m->min_ns, m->max_ns,
                  m->real_ns, m->newton_per_step, m->max_allocs_per_step);
      allocation_free = allocation_free && m->max_allocs_per_step == 0.0;
    }
  }
  const auto rk4 = measured(rep, "rk4/rigid/h=0.2");
  std::printf("\n=== RK45 (Dormand-Prince 5(4)), free body over %.0f s from the initial state ===\n", kRk45Span);
  std::printf("%-40s %14s %12s %12s %8s\n", "benchmark", "ns/sim-second", "steps/100s", "rhs/100s", "allocs");
  for (const Rk45Case& c : kRk45Cases) {
    if (const auto m = measured(rep, c.name)) {
      const auto& s = rep.samples().at(c.name).front().counters;
      std::printf("%-40s %14.1f %12.0f %12.0f %8.3g\n", c.name, m->cpu_ns / kRk45Span, s.at("steps_per_span"),
                  s.at("rhs_per_span"), m->max_allocs_per_step);
      allocation_free = allocation_free && m->max_allocs_per_step == 0.0;
    }
  }
  if (rk4) {
    std::printf("%-40s %14.1f %12.0f %12.0f   (for comparison: 5 steps per simulated second)\n",
                "rk4/rigid/h=0.2", rk4->cpu_ns / kStep, kRk45Span / kStep, 4.0 * kRk45Span / kStep);
  }

  std::printf("\n=== Ratios (same process, medians) ===\n");
  const auto ratio_line = [&](const char* label, const char* num, const char* den, double scale_num,
                              double scale_den) {
    const auto a = measured(rep, num);
    const auto b = measured(rep, den);
    if (a && b) {
      std::printf("%-62s %8.3f\n", label, (a->cpu_ns * scale_num) / (b->cpu_ns * scale_den));
    }
  };
  ratio_line("VI rigid / RK4 rigid (per step, h = 0.2)", "vi/rigid/h=0.2", "rk4/rigid/h=0.2", 1, 1);
  ratio_line("VI gyrostat const rho / RK4 rigid", "vi/gyrostat_const_rho/h=0.2", "rk4/rigid/h=0.2", 1, 1);
  ratio_line("VI gyrostat rho(t),tau(t) / RK4 same problem", "vi/gyrostat_rho(t)_tau(t)/h=0.2",
             "rk4/gyrostat_rho(t)_tau(t)/h=0.2", 1, 1);
  ratio_line("VI damper (h = 0.2) / VI rigid", "vi/damper_C=1/h=0.2", "vi/rigid/h=0.2", 1, 1);
  ratio_line("VI damper / RK4 damper (h = 0.2)", "vi/damper_C=1/h=0.2", "rk4/damper_C=1/h=0.2", 1, 1);
  ratio_line("midpoint rigid / RK4 rigid", "midpoint/rigid/h=0.2", "rk4/rigid/h=0.2", 1, 1);
  ratio_line("midpoint damper / RK4 damper", "midpoint/damper_C=1/h=0.2", "rk4/damper_C=1/h=0.2", 1, 1);
  ratio_line("RK45 default tol / RK4 h=0.2 (per simulated second)", kRk45Cases[0].name, "rk4/rigid/h=0.2",
             1.0 / kRk45Span, 1.0 / kStep);
  ratio_line("RK45 rtol 1e-9 / RK4 h=0.2 (per simulated second)", kRk45Cases[2].name, "rk4/rigid/h=0.2",
             1.0 / kRk45Span, 1.0 / kStep);

  std::printf("\n=== Targets ===\n");
  const auto verdict = [](bool ok) { return ok ? "PASS" : "MISS"; };
  const auto vi = measured(rep, "vi/rigid/h=0.2");
  const auto damper = measured(rep, "vi/damper_C=1/h=0.2");
  if (vi) {
    std::printf("%-52s %9.1f ns   %s\n", "VI rigid step <= 150 ns", vi->cpu_ns, verdict(vi->cpu_ns <= 150.0));
  }
  if (vi && rk4) {
    const double r = vi->cpu_ns / rk4->cpu_ns;
    std::printf("%-52s %9.3f      %s\n", "VI rigid step <= 1.2 x RK4 step", r, verdict(r <= 1.2));
  }
  if (vi && damper) {
    const double r = damper->cpu_ns / vi->cpu_ns;
    std::printf("%-52s %9.3f      %s\n", "VI damper step <= 3 x VI rigid step", r, verdict(r <= 3.0));
  }
  std::printf("%-52s %14s   %s\n", "zero heap allocations per step (all benchmarks)", "",
              allocation_free ? "PASS" : "FAIL");
  if (!allocation_free) {
    std::printf("*** HEAP ALLOCATION INSIDE A STEP: see the allocs column above ***\n");
  }
  return allocation_free;
}

// ---------------------------------------------------------------------------------------------
// Work–precision on the free body. Two criteria:
//   energy:   max_k |E_k − E₀|/E₀ ≤ tol over [0, T_E] (T_E = 10⁴ s), checked after every step
//             (RK45: at every 1 s output, which is where a user sees its state);
//   attitude: angle between q(T_A) and a reference at T_A = 100 s.
// For the fixed-step methods the search is over the step count N (h = T/N): doubling/halving to
// bracket, then bisection to 1 %. For RK45 the search is over RelTol on a grid of 10^(−1/4)
// steps (AbsTol = RelTol·10⁻³, ode45's ratio), loosest passing tolerance reported.
// A fixed step counts as infeasible if the integrator threw or had to subdivide it (then it was
// not that step any more); h is capped at 1 s (h|ω₀| = 1.13, past the VI's fold, vi_spec §7).
// Cost: CPU (and wall) time of the same run without monitoring, median of 3 fresh runs (1 with
// --quick).

enum class Method { vi, rk4, midpoint };

const char* method_name(Method m) {
  switch (m) {
    case Method::vi:
      return "vi";
    case Method::rk4:
      return "rk4";
    case Method::midpoint:
      return "midpoint";
  }
  return "?";
}

struct Trial {
  bool feasible = true;
  std::string why_infeasible;
  double error = 0.0;  // max relative energy error, or final attitude error (rad)
  long steps = 0;
  long rhs = 0;
  long newton = 0;
};

// Runs `Integrator` over n steps of t_end/n; `observe(p)` after each step returns an error sample.
template <class Integrator, class Observe>
Trial run_fixed(Integrator integrator, double t_end, long n, Observe observe) {
  Trial trial;
  const double h = t_end / static_cast<double>(n);
  try {
    for (long k = 0; k < n; ++k) {
      const StepReport r = integrator.advance(h);
      trial.rhs += r.rhs_evaluations;
      trial.newton += r.newton_iterations;
      if (r.substeps > 1) {
        trial.feasible = false;
        trial.why_infeasible = "step subdivided (Newton failed or > 90 deg per step)";
        return trial;
      }
      trial.error = std::max(trial.error, observe(integrator, k + 1 == n));
    }
  } catch (const IntegrationError& e) {
    trial.feasible = false;
    trial.why_infeasible = e.what();
    return trial;
  }
  trial.steps = n;
  return trial;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

struct Cost {
  double cpu_ms = 0.0;
  double wall_ms = 0.0;
};

// Median CPU and wall time of `repeats` runs. CPU time is the figure compared: on 2 shared cores
// the wall clock also counts the time other processes held the core.
template <class F>
Cost median_cost(int repeats, F run) {
  std::vector<double> cpu, wall;
  for (int i = 0; i < repeats; ++i) {
    const double c0 = thread_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    run();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(thread_cpu_ms() - c0);
  }
  return {median(cpu), median(wall)};
}

struct Criterion {
  const char* label;
  bool energy;      // else attitude
  double tolerance;
  double t_end;
};

struct Answer {
  std::string method;
  std::string setting;
  bool found = false;
  std::string note;
  Trial trial;
  Cost cost;
};

class WorkPrecision {
 public:
  WorkPrecision(bool quick) : quick_(quick), repeats_(quick ? 1 : 3) {
    // Attitude reference at T_A: RK4 at h = 5e-4 (its error there is ~1e-15 by the h⁴ scaling of
    // vi_spec §10.1), cross-checked against RK4 at h = 1e-3 and RK45 at RelTol 1e-12.
    reference_ = run_reference(200'000);
    const Quat coarse = run_reference(100'000);
    DormandPrinceOptions tight;
    tight.relative_tolerance = 1e-12;
    tight.absolute_tolerance = 1e-15;
    auto rk45 = started<DormandPrinceIntegrator>(free_body(), tight);
    rk45.advance(kAttitudeSpan);
    std::printf("attitude reference q(%.0f s): RK4 h=5e-4; |RK4 h=1e-3 - ref| = %.2e rad, |RK45 rtol 1e-12 - ref| = %.2e rad\n",
                kAttitudeSpan, angle_between(normalized(coarse), reference_),
                angle_between(normalized(rk45.state().q_BN), reference_));
    // Largest |ω| on the orbit (the free body is periodic in ω; 100 s > 6 periods).
    auto rk4 = started<Rk4Integrator>(free_body());
    for (int k = 0; k < 100'000; ++k) {
      rk4.advance(1e-3);
      max_rate_ = std::max(max_rate_, rk4.state().omega_BN_B.norm());
    }
    std::printf("max |omega| on the free-body orbit: %.4f rad/s (|omega0| = %.4f)\n", max_rate_,
                initial_state().omega_BN_B.norm());
  }

  double max_rate() const { return max_rate_; }

  Answer fixed_step(Method method, const Criterion& c) const {
    switch (method) {
      case Method::vi:
        return search_fixed<VariationalIntegrator>(method, c);
      case Method::rk4:
        return search_fixed<Rk4Integrator>(method, c);
      case Method::midpoint:
        return search_fixed<MidpointIntegrator>(method, c);
    }
    return {};
  }

  // The VI at the step vi_spec §7 recommends for accuracy, h·max|ω| = 0.5 rad, rather than at its
  // feasibility limit: the honest operating point when the energy criterion cannot bind it.
  Answer vi_at_recommended_step(const Criterion& c) const {
    Answer a;
    a.method = "vi";
    const long n = std::lround(std::ceil(c.t_end * max_rate_ / 0.5));
    a.trial = trial<VariationalIntegrator>(c, n, true);
    a.found = a.trial.feasible;
    const double h = c.t_end / static_cast<double>(n);
    char buf[96];
    std::snprintf(buf, sizeof buf, "h %.4g (h|w|max %.3g)", h, h * max_rate_);
    a.setting = buf;
    a.note = a.trial.error <= c.tolerance ? "at the accuracy-recommended step h|w|max = 0.5 (vi_spec 7)"
                                          : "FAILS at the accuracy-recommended step";
    a.cost = median_cost(repeats_, [&] { trial<VariationalIntegrator>(c, n, false); });
    return a;
  }

  Answer rk45(const Criterion& c) const {
    Answer a;
    a.method = "rk45";
    for (int k = 0; k <= 40; ++k) {  // RelTol 1e-3 … 1e-13
      const double rtol = std::pow(10.0, -3.0 - 0.25 * k);
      const Trial t = rk45_trial(c, rtol, /*monitor=*/true);
      if (t.feasible && t.error <= c.tolerance) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "RelTol %.2g", rtol);
        a.setting = buf;
        a.found = true;
        a.trial = t;
        a.cost = median_cost(repeats_, [&] { rk45_trial(c, rtol, /*monitor=*/false); });
        return a;
      }
    }
    a.note = "no tolerance down to 1e-13 passed";
    return a;
  }

 private:
  static constexpr double kAttitudeSpan = 100.0;

  static Quat run_reference(long n) {
    auto rk4 = started<Rk4Integrator>(free_body());
    const double h = kAttitudeSpan / static_cast<double>(n);
    for (long k = 0; k < n; ++k) {
      rk4.advance(h);
    }
    return normalized(rk4.state().q_BN);
  }

  template <class Integrator>
  Trial trial(const Criterion& c, long n, bool monitor) const {
    const auto integrator = started<Integrator>(free_body());
    const double e0 = integrator.energy();
    const Quat& ref = reference_;
    if (!monitor) {
      return run_fixed(integrator, c.t_end, n, [](const Propagator&, bool) { return 0.0; });
    }
    if (c.energy) {
      return run_fixed(integrator, c.t_end, n,
                       [e0](const Propagator& p, bool) { return relative_energy_error(p, e0); });
    }
    return run_fixed(integrator, c.t_end, n, [&ref](const Propagator& p, bool last) {
      return last ? angle_between(normalized(p.state().q_BN), ref) : 0.0;
    });
  }

  // Smallest step count (largest h) that passes, with h ≤ 1 s.
  template <class Integrator>
  Answer search_fixed(Method method, const Criterion& c) const {
    Answer a;
    a.method = method_name(method);
    const long n_min = std::lround(std::ceil(c.t_end / 1.0));
    const long n_max = quick_ ? 20'000'000 : 100'000'000;
    const auto passes = [&](long n, Trial& out) {
      out = trial<Integrator>(c, n, true);
      return out.feasible && out.error <= c.tolerance;
    };
    long n = std::max(n_min, std::lround(c.t_end / kStep));
    Trial t;
    long pass_n = 0, fail_n = 0;
    Trial pass_trial, fail_trial;
    if (passes(n, t)) {
      pass_n = n;
      pass_trial = t;
      while (pass_n > n_min) {  // try larger steps
        const long m = std::max(n_min, pass_n / 2);
        if (passes(m, t)) {
          pass_n = m;
          pass_trial = t;
        } else {
          fail_n = m;
          fail_trial = t;
          break;
        }
      }
    } else {
      fail_n = n;
      fail_trial = t;
      while (true) {  // smaller steps
        const long m = fail_n * 2;
        if (m > n_max) {
          a.note = "no step count up to " + std::to_string(n_max) + " passed";
          return a;
        }
        if (passes(m, t)) {
          pass_n = m;
          pass_trial = t;
          break;
        }
        fail_n = m;
        fail_trial = t;
      }
    }
    // Bisect between fail_n < pass_n to 1 %.
    while (fail_n != 0 && static_cast<double>(pass_n - fail_n) > 0.01 * static_cast<double>(pass_n)) {
      const long m = (pass_n + fail_n) / 2;
      if (passes(m, t)) {
        pass_n = m;
        pass_trial = t;
      } else {
        fail_n = m;
        fail_trial = t;
      }
    }
    a.found = true;
    a.trial = pass_trial;
    const double h = c.t_end / static_cast<double>(pass_n);
    char buf[96];
    std::snprintf(buf, sizeof buf, "h %.4g (h|w|max %.3g)", h, h * max_rate_);
    a.setting = buf;
    if (fail_n == 0) {
      a.note = "passes at the cap h = 1 s";
    } else if (!fail_trial.feasible) {
      a.note = "limited by feasibility at h " + std::to_string(c.t_end / static_cast<double>(fail_n)).substr(0, 6) +
               ": " + fail_trial.why_infeasible.substr(0, 70);
    } else {
      char e[64];
      std::snprintf(e, sizeof e, "limited by accuracy (err %.2g at h %.4g)", fail_trial.error,
                    c.t_end / static_cast<double>(fail_n));
      a.note = e;
    }
    a.cost = median_cost(repeats_, [&] { trial<Integrator>(c, pass_n, false); });
    return a;
  }

  Trial rk45_trial(const Criterion& c, double rtol, bool monitor) const {
    DormandPrinceOptions options;
    options.relative_tolerance = rtol;
    options.absolute_tolerance = 1e-3 * rtol;
    auto rk45 = started<DormandPrinceIntegrator>(free_body(), options);
    const double e0 = rk45.energy();
    Trial t;
    try {
      if (c.energy) {
        const long outputs = std::lround(c.t_end);  // 1 s output interval
        for (long k = 0; k < outputs; ++k) {
          rk45.advance(1.0);
          if (monitor) {
            t.error = std::max(t.error, relative_energy_error(rk45, e0));
          }
        }
      } else {
        rk45.advance(c.t_end);
        t.error = angle_between(normalized(rk45.state().q_BN), reference_);
      }
    } catch (const IntegrationError& e) {
      t.feasible = false;
      t.why_infeasible = e.what();
    }
    t.steps = rk45.accepted_steps() + rk45.rejected_steps();
    t.rhs = rk45.rhs_evaluations();
    return t;
  }

  bool quick_;
  int repeats_;
  Quat reference_;
  double max_rate_ = 0.0;
};

void print_work_precision(bool quick) {
  const double t_energy = quick ? 1.0e3 : 1.0e4;
  std::printf("\n=== Work-precision, free body (I = diag(1,2,3), omega0 = [pi/4, -pi/5, pi/6]) ===\n");
  const WorkPrecision wp(quick);
  const Criterion criteria[] = {
      {"energy <= 1e-6", true, 1e-6, t_energy},
      {"energy <= 1e-9", true, 1e-9, t_energy},
      {"attitude <= 1e-3 rad", false, 1e-3, 100.0},
      {"attitude <= 1e-6 rad", false, 1e-6, 100.0},
  };
  for (const Criterion& c : criteria) {
    std::printf("\n-- %s over %.0f s (%s) --\n", c.label, c.t_end,
                c.energy ? "max relative energy error, every step" : "attitude error at the end vs reference");
    std::printf("%-9s %-28s %10s %11s %11s %10s %9s %9s %9s  %s\n", "method", "setting", "steps", "rhs evals",
                "Newton its", "error", "cpu ms", "wall ms", "cpu/RK4", "what limited it");
    std::vector<Answer> answers;
    for (Method m : {Method::rk4, Method::vi, Method::midpoint}) {
      answers.push_back(wp.fixed_step(m, c));
    }
    if (c.energy) {
      answers.push_back(wp.vi_at_recommended_step(c));
    }
    answers.push_back(wp.rk45(c));
    const double rk4_ms = answers.front().found ? answers.front().cost.cpu_ms : 0.0;
    for (const Answer& a : answers) {
      if (!a.found) {
        std::printf("%-9s %-28s %s\n", a.method.c_str(), "-", a.note.c_str());
        continue;
      }
      std::printf("%-9s %-28s %10ld %11ld %11ld %10.2e %9.2f %9.2f %9.3g  %s\n", a.method.c_str(), a.setting.c_str(),
                  a.trial.steps, a.trial.rhs, a.trial.newton, a.trial.error, a.cost.cpu_ms, a.cost.wall_ms,
                  rk4_ms > 0.0 ? a.cost.cpu_ms / rk4_ms : 0.0, a.note.c_str());
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Own flags first; the rest goes to Google Benchmark, with our defaults in front so that the
  // user's flags (parsed later) win.
  bool quick = false;
  bool work_precision = true;
  if (const char* env = std::getenv("QVSIM_BENCH_QUICK"); env != nullptr && std::strcmp(env, "0") != 0) {
    quick = true;
  }
  std::vector<char*> args{argv[0]};
  std::string repetitions = "--benchmark_repetitions=7";
  std::string min_time = "--benchmark_min_time=0.3";
  std::string interleave = "--benchmark_enable_random_interleaving=true";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      quick = true;
    } else if (std::strcmp(argv[i], "--no-work-precision") == 0) {
      work_precision = false;
    }
  }
  if (quick) {
    repetitions = "--benchmark_repetitions=1";
    min_time = "--benchmark_min_time=0.05";
  }
  args.push_back(repetitions.data());
  args.push_back(min_time.data());
  args.push_back(interleave.data());
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") != 0 && std::strcmp(argv[i], "--no-work-precision") != 0) {
      args.push_back(argv[i]);
    }
  }
  int n_args = static_cast<int>(args.size());
  args.push_back(nullptr);

  for (const StepCase& c : kStepCases) {
    benchmark::RegisterBenchmark(c.name, c.run)->Unit(benchmark::kNanosecond);
  }
  for (const Rk45Case& c : kRk45Cases) {
    benchmark::RegisterBenchmark(c.name, rk45_span, c.rel_tol, c.abs_tol)->Unit(benchmark::kMicrosecond);
  }
  benchmark::Initialize(&n_args, args.data());
  if (benchmark::ReportUnrecognizedArguments(n_args, args.data())) {
    return 2;
  }
  // The allocation counter must see an allocation, or its zeros below would mean nothing.
  const long long probe_before = g_heap_allocations.load();
  {
    auto* probe = new std::string(64, 'x');
    benchmark::DoNotOptimize(probe);
    delete probe;
  }
  if (g_heap_allocations.load() == probe_before) {
    std::printf("*** the heap allocation counter is not active (operator new not replaced) ***\n");
    return 1;
  }

  CapturingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  const bool allocation_free = print_summary(reporter);
  for (const std::string& e : reporter.errors()) {
    std::printf("benchmark error: %s\n", e.c_str());
  }
  if (work_precision) {
    print_work_precision(quick);
  }
  return allocation_free && reporter.errors().empty() ? 0 : 1;
}
