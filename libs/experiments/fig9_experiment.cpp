#include "experiments/fig9_experiment.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <thread>

#include <Eigen/Cholesky>

#include "estimation/mekf.hpp"
#include "estimation/random_stream.hpp"
#include "estimation/triad.hpp"
#include "estimation/vector_sensor.hpp"
#include "physics/rk4_integrator.hpp"

namespace qvsim::experiments {
namespace {

using estimation::derive_seed;
using estimation::make_propagator;
using estimation::Matrix6d;
using estimation::Mekf;
using estimation::MekfOptions;
using estimation::MekfState;
using estimation::PredictStatus;
using estimation::RandomStream;
using estimation::substep_count;
using estimation::TorqueFreeModel;
using estimation::triad;
using estimation::TriadSolution;
using estimation::UpdateStatus;
using estimation::Vector6d;
using estimation::VectorMeasurement;
using estimation::VectorSensor;
using estimation::VectorSensorConfig;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Truth at t_k = kΔt, k = 0..K.
using Truth = std::vector<physics::AttitudeState>;

int sample_count(double duration_s, double period_s) {
  return static_cast<int>(std::floor(duration_s / period_s + 1e-9));
}

Truth integrate_truth(const Fig9Scenario& s, double period_s) {
  physics::SpacecraftModel body;
  body.inertia_B = s.inertia_B;
  physics::Rk4Integrator rk4(body);
  physics::AttitudeState x;
  x.omega_BN_B = s.omega0_B;
  rk4.reset(x);
  const int k_max = sample_count(s.duration_s, period_s);
  const int n = substep_count(period_s, s.truth_step_s);
  const double h = period_s / n;
  Truth truth;
  truth.reserve(static_cast<std::size_t>(k_max) + 1);
  truth.push_back(rk4.state());
  for (int k = 1; k <= k_max; ++k) {
    for (int i = 0; i < n; ++i) {
      rk4.advance(h);
    }
    physics::AttitudeState sample = rk4.state();
    sample.t_s = k * period_s;
    sample.q_BN = physics::normalized(sample.q_BN);
    truth.push_back(sample);
  }
  return truth;
}

struct RunMetrics {
  double sum_sq_deg = 0.0;
  double sum_nees = 0.0;
  long samples = 0;
  bool diverged = false;
};

using Pair = std::array<VectorMeasurement, 2>;

RunMetrics run_filter(const Fig9Config& config, FilterId filter, const TorqueFreeModel& model,
                      const Truth& truth, const std::vector<Pair>& measurements, const MekfState& initial) {
  MekfOptions options;
  options.process_noise_psd = config.process_noise_psd;
  options.update.mode = config.update_mode;
  Mekf mekf(make_propagator(filter, model, config.h_max_s), initial, options);
  RunMetrics m;
  double error_deg = 0.0;
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const physics::AttitudeState& x = truth[k];
    if (mekf.predict_to(x.t_s) != PredictStatus::ok || mekf.update(measurements[k]) != UpdateStatus::applied) {
      m.diverged = true;
      return m;
    }
    const MekfState& est = mekf.state();
    Vector6d dx;
    dx.head<3>() = physics::log_map(est.q_BN.conjugate() * x.q_BN);
    dx.tail<3>() = x.omega_BN_B - est.omega_BN_B;
    error_deg = physics::angle_between(est.q_BN, x.q_BN) * kRadToDeg;
    if (x.t_s >= config.scenario.metrics_start_s - 1e-9) {
      const Eigen::LLT<Matrix6d> llt(est.P);
      if (llt.info() != Eigen::Success) {
        m.diverged = true;
        return m;
      }
      m.sum_sq_deg += error_deg * error_deg;
      m.sum_nees += dx.dot(llt.solve(dx));
      ++m.samples;
    }
  }
  m.diverged = !(error_deg <= config.divergence_threshold_deg);
  return m;
}

// All filters of one (seed, period): same measurements, same ω̂₀.
std::vector<RunMetrics> run_job(const Fig9Config& config, const TorqueFreeModel& model, const Truth& truth,
                                std::uint64_t seed) {
  const Fig9Scenario& s = config.scenario;
  VectorSensorConfig sun_config;
  sun_config.sensor_id = 0;
  sun_config.reference_N = s.sun_N;
  sun_config.sigma = s.sigma;
  VectorSensorConfig mag_config = sun_config;
  mag_config.sensor_id = 1;
  mag_config.reference_N = s.mag_N;
  VectorSensor sun(sun_config, derive_seed(seed, 1));
  VectorSensor mag(mag_config, derive_seed(seed, 2));
  RandomStream rate_noise(derive_seed(seed, 3));

  std::vector<Pair> measurements;
  measurements.reserve(truth.size());
  for (const physics::AttitudeState& x : truth) {
    const VectorMeasurement a = sun.measure(x.t_s, x.q_BN);
    const VectorMeasurement b = mag.measure(x.t_s, x.q_BN);
    measurements.push_back({a, b});
  }
  const TriadSolution fix = triad(measurements[0][0].b_B, measurements[0][1].b_B, s.sun_N, s.mag_N, s.sigma, s.sigma);
  MekfState initial;
  initial.t_s = truth.front().t_s;
  initial.q_BN = fix.q_BN;
  initial.omega_BN_B = s.omega0_B + s.sigma_omega0 * rate_noise.normal3();
  initial.P.setZero();
  initial.P.topLeftCorner<3, 3>() = fix.covariance_B;
  initial.P.bottomRightCorner<3, 3>() = s.sigma_omega0 * s.sigma_omega0 * Eigen::Matrix3d::Identity();

  std::vector<RunMetrics> out;
  out.reserve(config.filters.size());
  for (FilterId f : config.filters) {
    out.push_back(run_filter(config, f, model, truth, measurements, initial));
  }
  return out;
}

void validate(const Fig9Config& c) {
  if (c.filters.empty() || c.periods_s.empty()) {
    throw std::invalid_argument("fig9: need at least one filter and one period");
  }
  if (c.seeds < 1 || c.threads < 1) {
    throw std::invalid_argument("fig9: seeds and threads must be >= 1");
  }
  for (double p : c.periods_s) {
    if (!(p > 0.0) || !(p <= c.scenario.duration_s)) {
      throw std::invalid_argument("fig9: every period must be > 0 and <= the duration");
    }
  }
  if (!(c.h_max_s > 0.0) || !(c.scenario.truth_step_s > 0.0) || !(c.process_noise_psd >= 0.0)) {
    throw std::invalid_argument("fig9: h_max and the truth step must be > 0, q_w >= 0");
  }
}

}  // namespace

std::vector<FilterId> fig9_default_filters() {
  return {FilterId::ekf_eu, FilterId::ekf_e1, FilterId::ekf_es, FilterId::ekf_ds, FilterId::vi_1, FilterId::vi_s};
}

std::vector<Fig9Cell> run_fig9(const Fig9Config& config, const Fig9Progress& progress) {
  validate(config);
  const TorqueFreeModel model(config.scenario.inertia_B);
  std::vector<Truth> truths;
  for (double p : config.periods_s) {
    truths.push_back(integrate_truth(config.scenario, p));
  }

  // Job j = (period j / seeds, seed j % seeds); each writes only its own slot.
  const int periods = static_cast<int>(config.periods_s.size());
  const int jobs = periods * config.seeds;
  std::vector<std::vector<RunMetrics>> results(static_cast<std::size_t>(jobs));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards done, error and the progress callback
  int done = 0;
  std::exception_ptr error;
  const auto worker = [&] {
    for (int j = next++; j < jobs && !failed; j = next++) {
      try {
        const auto p = static_cast<std::size_t>(j / config.seeds);
        const std::uint64_t seed = config.first_seed + static_cast<std::uint64_t>(j % config.seeds);
        results[static_cast<std::size_t>(j)] = run_job(config, model, truths[p], seed);
        const std::lock_guard<std::mutex> lock(mutex);
        ++done;
        if (progress) {
          progress(done, jobs);
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) {
          error = std::current_exception();
        }
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < config.threads; ++i) {
    pool.emplace_back(worker);
  }
  worker();
  for (std::thread& t : pool) {
    t.join();
  }
  if (error) {
    std::rethrow_exception(error);
  }

  std::vector<Fig9Cell> cells;
  for (std::size_t f = 0; f < config.filters.size(); ++f) {
    for (int p = 0; p < periods; ++p) {
      Fig9Cell cell;
      cell.filter = config.filters[f];
      cell.period_s = config.periods_s[static_cast<std::size_t>(p)];
      cell.runs = config.seeds;
      double sum_sq = 0.0;
      double sum_nees = 0.0;
      long samples = 0;
      for (int s = 0; s < config.seeds; ++s) {
        const RunMetrics& m = results[static_cast<std::size_t>(p * config.seeds + s)][f];
        if (m.diverged) {
          ++cell.diverged;
          continue;
        }
        sum_sq += m.sum_sq_deg;
        sum_nees += m.sum_nees;
        samples += m.samples;
      }
      const double nan = std::numeric_limits<double>::quiet_NaN();
      cell.rms_deg = samples > 0 ? std::sqrt(sum_sq / static_cast<double>(samples)) : nan;
      cell.nees = samples > 0 ? sum_nees / static_cast<double>(samples) : nan;
      cells.push_back(cell);
    }
  }
  return cells;
}

}  // namespace qvsim::experiments
