// Cost of one MEKF cycle (predict to the next sample + one batch update of the sun and
// magnetometer vectors) for each Fig. 9 filter, on the mekf_spec §2 scenario, at Δt = 0.1 s
// (one substep for every propagator) and Δt = 1 s (ten 0.1 s substeps for ekf-es/ekf-ds/vi-s).
// The reference is one plain VI step (physics::VariationalIntegrator::advance(0.1), no transition
// matrix) from the same state; after the usual table, the ratios to it are printed.
// Target (issue): ≤ 5 µs for ekf-ds with one substep.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "estimation/filter_registry.hpp"
#include "estimation/mekf.hpp"
#include "estimation/triad.hpp"
#include "estimation/vector_sensor.hpp"
#include "experiments/fig9_experiment.hpp"
#include "physics/rk4_integrator.hpp"
#include "physics/variational_integrator.hpp"

namespace {

using namespace qvsim;
using estimation::FilterId;

const experiments::Fig9Scenario kScenario;

physics::SpacecraftModel body() {
  physics::SpacecraftModel m;
  m.inertia_B = kScenario.inertia_B;
  return m;
}

physics::AttitudeState start() {
  physics::AttitudeState x;
  x.omega_BN_B = kScenario.omega0_B;
  return x;
}

// 400 s of truth-generated measurement pairs at period Δt, and the TRIAD start.
struct Data {
  std::vector<std::vector<estimation::VectorMeasurement>> pairs;
  estimation::MekfState initial;
};

Data make_data(double period) {
  physics::Rk4Integrator truth(body());
  truth.reset(start());
  estimation::VectorSensorConfig c;
  c.sigma = kScenario.sigma;
  c.reference_N = kScenario.sun_N;
  estimation::VectorSensor sun(c, 1);
  c.sensor_id = 1;
  c.reference_N = kScenario.mag_N;
  estimation::VectorSensor mag(c, 2);
  Data d;
  const int n = static_cast<int>(kScenario.duration_s / period + 0.5);
  for (int k = 0; k <= n; ++k) {
    if (k > 0) {
      for (int i = 0; i < 10; ++i) {
        truth.advance(period / 10);
      }
    }
    const physics::Quat q = physics::normalized(truth.state().q_BN);
    d.pairs.push_back({sun.measure(k * period, q), mag.measure(k * period, q)});
  }
  const estimation::TriadSolution fix = estimation::triad(d.pairs[0][0].b_B, d.pairs[0][1].b_B, kScenario.sun_N,
                                                          kScenario.mag_N, kScenario.sigma, kScenario.sigma);
  d.initial.q_BN = fix.q_BN;
  d.initial.omega_BN_B = kScenario.omega0_B;
  d.initial.P.setZero();
  d.initial.P.topLeftCorner<3, 3>() = fix.covariance_B;
  d.initial.P.bottomRightCorner<3, 3>() =
      kScenario.sigma_omega0 * kScenario.sigma_omega0 * Eigen::Matrix3d::Identity();
  return d;
}

void BM_ViStep(benchmark::State& state) {
  physics::VariationalIntegrator vi(body());
  vi.reset(start());
  for (auto _ : state) {
    benchmark::DoNotOptimize(vi.advance(0.1));
  }
}
BENCHMARK(BM_ViStep)->Unit(benchmark::kMicrosecond);

void BM_ViStepWithTransitionMatrix(benchmark::State& state) {
  physics::VariationalOptions options;
  options.compute_transition_matrix = true;
  physics::VariationalIntegrator vi(body(), options);
  vi.reset(start());
  for (auto _ : state) {
    benchmark::DoNotOptimize(vi.advance(0.1));
  }
}
BENCHMARK(BM_ViStepWithTransitionMatrix)->Unit(benchmark::kMicrosecond);

// range(0): the index of a filter in estimation::kFilterIds, range(1): Δt in ms.
void BM_PredictUpdate(benchmark::State& state) {
  const FilterId filter = estimation::kFilterIds.at(static_cast<std::size_t>(state.range(0)));
  const double period = static_cast<double>(state.range(1)) / 1000.0;
  const Data data = make_data(period);
  const estimation::TorqueFreeModel model(kScenario.inertia_B);
  estimation::Mekf mekf(estimation::make_propagator(filter, model, 0.1), data.initial);
  std::size_t k = 1;
  for (auto _ : state) {
    if (k == data.pairs.size()) {  // 400 s done: start over (rare, outside the timing)
      state.PauseTiming();
      mekf.set_state(data.initial);
      k = 1;
      state.ResumeTiming();
    }
    const estimation::PredictStatus p = mekf.predict_to(data.pairs[k][0].t_s);
    const estimation::UpdateStatus u = mekf.update(data.pairs[k]);
    if (p != estimation::PredictStatus::ok || u != estimation::UpdateStatus::applied) {
      state.SkipWithError("filter failure");
      break;
    }
    ++k;
  }
  state.SetLabel(std::string(estimation::filter_name(filter)) + " dt=" + std::to_string(period).substr(0, 3) + "s");
}
BENCHMARK(BM_PredictUpdate)
    ->ArgsProduct({benchmark::CreateDenseRange(0, static_cast<int>(estimation::kFilterIds.size()) - 1, 1),
                   {100, 1000}})
    ->Unit(benchmark::kMicrosecond);

// The usual console table, then each benchmark's CPU time as a multiple of BM_ViStep's (CPU time,
// not wall time, so that a loaded machine does not distort the ratios).
class RatioReporter final : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(isatty(fileno(stdout)) ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && !r.error_occurred && r.time_unit == benchmark::kMicrosecond) {
        const std::string name = r.report_label.empty() ? r.benchmark_name() : r.report_label;
        rows_.push_back({name, r.GetAdjustedCPUTime()});
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    double vi_us = 0.0;
    for (const Row& row : rows_) {
      if (row.name == "BM_ViStep") {
        vi_us = row.us;
      }
    }
    if (vi_us <= 0.0) {
      return;
    }
    std::printf("\n%-34s %10s %14s\n", "per cycle (predict + update)", "cpu us", "x one VI step");
    for (const Row& row : rows_) {
      std::printf("%-34s %10.3f %14.2f\n", row.name.c_str(), row.us, row.us / vi_us);
    }
  }

 private:
  struct Row {
    std::string name;
    double us;
  };
  std::vector<Row> rows_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
