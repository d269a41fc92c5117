#include "report/figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

namespace qvsim::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One sample per key, the last received winning, ordered by key.
template <class Key, class T, class KeyOf>
std::map<Key, const Received<T>*> last_per(const std::vector<Received<T>>& samples, KeyOf key_of) {
  std::map<Key, const Received<T>*> out;
  for (const Received<T>& s : samples) {
    out[key_of(s.sample)] = &s;
  }
  return out;
}

template <class T>
std::map<std::uint64_t, const Received<T>*> last_per_tick(const std::vector<Received<T>>& samples) {
  return last_per<std::uint64_t>(samples, [](const T& s) { return s.header.tick; });
}

double relative(double change, double scale) { return scale == 0.0 ? kNaN : change / scale; }

// The p-th percentile by nearest rank of sorted, non-empty values.
double nearest_rank(const std::vector<double>& sorted, std::size_t percent) {
  const std::size_t rank = std::max<std::size_t>(1, (percent * sorted.size() + 99) / 100);
  return sorted[rank - 1];
}

double rate(std::size_t n, double span) { return n >= 2 && span > 0.0 ? static_cast<double>(n - 1) / span : kNaN; }

template <class T>
std::uint64_t sequence_gaps(const std::vector<Received<T>>& samples) {
  std::map<std::string, std::set<std::uint64_t>> seqs;
  for (const Received<T>& s : samples) {
    seqs[s.sample.header.source].insert(s.sample.header.seq);
  }
  std::uint64_t gaps = 0;
  for (const auto& [source, seen] : seqs) {
    gaps += (*seen.rbegin() - *seen.begin() + 1) - seen.size();
  }
  return gaps;
}

TopicFigures topic_figures(const Recording& r, const ChannelTally& c) {
  TopicFigures t;
  t.topic = c.topic;
  t.schema_name = c.schema_name;
  t.messages = c.messages;
  t.kept = c.kept;
  t.decode_failures = c.decode_failures;
  t.invalid = c.invalid;
  t.rate_wall_hz = rate(c.messages, static_cast<double>(c.last_log_time_ns - c.first_log_time_ns) * 1e-9);
  t.rate_sim_hz = kNaN;
  if (c.id) {
    visit_series(r, *c.id, [&](const auto& kept) {
      if (!kept.empty()) {
        const auto [lo, hi] = std::minmax_element(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
          return a.sample.header.sim_time_s < b.sample.header.sim_time_s;
        });
        t.rate_sim_hz = rate(kept.size(), hi->sample.header.sim_time_s - lo->sample.header.sim_time_s);
      }
      t.sequence_gaps = sequence_gaps(kept);
    });
  }
  t.latency = latency_stats(c.latency_ms);
  return t;
}

AttitudeFigures attitude_figures(const std::vector<AttitudeErrorRow>& rows, double second_half_from_s) {
  AttitudeFigures a;
  a.matched = rows.size();
  a.final_tick = rows.back().tick;
  a.final_rad = rows.back().angle_rad;
  double sum_sq = 0.0;
  double late_sum_sq = 0.0;
  std::size_t late = 0;
  Eigen::Vector3d axis_sum_sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d within = Eigen::Vector3d::Zero();
  for (const AttitudeErrorRow& row : rows) {
    sum_sq += row.angle_rad * row.angle_rad;
    a.max_rad = std::max(a.max_rad, row.angle_rad);
    if (row.t_s >= second_half_from_s) {
      late_sum_sq += row.angle_rad * row.angle_rad;
      ++late;
    }
    axis_sum_sq += row.dtheta_B.cwiseAbs2();
    for (int i = 0; i < 3; ++i) {
      within[i] += std::abs(row.dtheta_B[i]) <= row.sigma3_B[i] ? 1.0 : 0.0;  // NaN σ: not within
    }
  }
  const double n = static_cast<double>(rows.size());
  a.rms_rad = std::sqrt(sum_sq / n);
  a.rms_second_half_rad = late > 0 ? std::sqrt(late_sum_sq / static_cast<double>(late)) : kNaN;
  a.rms_axis_rad = (axis_sum_sq / n).cwiseSqrt();
  a.within_3sigma = within / n;
  return a;
}

std::vector<ResidualFigures> residual_figures(const std::vector<ResidualRow>& rows) {
  std::map<std::uint32_t, ResidualFigures> by_sensor;
  for (const ResidualRow& row : rows) {
    ResidualFigures& f = by_sensor[row.sensor_id];
    f.sensor_id = row.sensor_id;
    ++f.count;
    f.rms_B += row.r_B.cwiseAbs2();  // sums until the end
    f.rms_norm += row.r_B.squaredNorm();
    f.mean_sigma += row.sigma;
  }
  std::vector<ResidualFigures> out;
  for (auto& [id, f] : by_sensor) {
    const double n = static_cast<double>(f.count);
    f.rms_B = (f.rms_B / n).cwiseSqrt();
    f.rms_norm = std::sqrt(f.rms_norm / n);
    f.mean_sigma /= n;
    out.push_back(f);
  }
  return out;
}

}  // namespace

Series build_series(const Recording& r, const std::optional<physics::Quat>& target_q_RN) {
  Series s;
  const auto truth = last_per_tick(r.truth);
  const auto estimates = last_per_tick(r.estimates);
  for (const auto& [tick, t] : truth) {
    const messages::TruthState& x = t->sample;
    const messages::TruthState& x0 = truth.begin()->second->sample;
    s.truth.push_back({t, relative(x.energy_J - x0.energy_J, x0.energy_J),
                       relative((x.H_N - x0.H_N).norm(), x0.H_N.norm()),
                       target_q_RN ? physics::angle_between(*target_q_RN, x.q_BN) : kNaN});
  }
  for (const auto& [tick, e] : estimates) {
    s.estimates.push_back(e);
    const auto t = truth.find(tick);
    if (t == truth.end()) {
      ++s.estimates_without_truth;
      continue;
    }
    const messages::AttitudeEstimate& est = e->sample;
    AttitudeErrorRow row;
    row.tick = tick;
    row.t_s = est.header.sim_time_s;
    row.dtheta_B = physics::log_map(physics::hamilton(physics::conjugate(est.q_BN), t->second->sample.q_BN));
    row.angle_rad = row.dtheta_B.norm();
    for (int i = 0; i < 3; ++i) {
      const bool usable = est.covariance.rows() > i && est.covariance(i, i) >= 0.0;
      row.sigma3_B[i] = usable ? 3.0 * std::sqrt(est.covariance(i, i)) : kNaN;
    }
    s.attitude_error.push_back(row);
  }
  for (const auto& [tick, c] : last_per_tick(r.commands)) {
    s.commands.push_back(c);
  }
  using SensorTick = std::pair<std::uint64_t, std::uint32_t>;
  const auto measurements = last_per<SensorTick>(
      r.vectors, [](const messages::VectorMeasurement& m) { return SensorTick(m.header.tick, m.sensor_id); });
  for (const auto& [key, m] : measurements) {
    const auto e = estimates.find(key.first);
    if (e == estimates.end()) {
      ++s.measurements_without_estimate;
      continue;
    }
    const messages::VectorMeasurement& v = m->sample;
    s.residuals.push_back({key.first, v.header.sim_time_s, v.sensor_id,
                           v.b_B - physics::dcm(e->second->sample.q_BN).transpose() * v.r_N, v.sigma});
  }
  return s;
}

LatencyStats latency_stats(std::vector<double> latency_ms) {
  LatencyStats l;
  l.count = latency_ms.size();
  if (latency_ms.empty()) {
    l.p50_ms = l.p99_ms = l.max_ms = l.mean_ms = kNaN;
    return l;
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  l.p50_ms = nearest_rank(latency_ms, 50);
  l.p99_ms = nearest_rank(latency_ms, 99);
  l.max_ms = latency_ms.back();
  double sum = 0.0;
  for (double x : latency_ms) {
    sum += x;
  }
  l.mean_ms = sum / static_cast<double>(latency_ms.size());
  return l;
}

Figures compute_figures(const Recording& r, const Series& s) {
  Figures f;
  f.ticks = s.truth.size();
  double t_first = 0.0;
  if (!s.truth.empty()) {
    const messages::Header& first = s.truth.front().state->sample.header;
    const messages::Header& last = s.truth.back().state->sample.header;
    f.first_tick = first.tick;
    f.last_tick = last.tick;
    t_first = first.sim_time_s;
    f.duration_sim_s = last.sim_time_s - first.sim_time_s;
  } else {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const bus::TopicId id : bus::kAllTopics) {
      visit_series(r, id, [&](const auto& kept) {
        for (const auto& k : kept) {
          lo = std::min(lo, k.sample.header.sim_time_s);
          hi = std::max(hi, k.sample.header.sim_time_s);
        }
      });
    }
    t_first = std::isfinite(lo) ? lo : 0.0;
    f.duration_sim_s = std::isfinite(lo) ? hi - lo : 0.0;
  }
  std::uint64_t log_lo = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t log_hi = 0;
  for (const auto& [id, c] : r.channels) {
    f.topics.push_back(topic_figures(r, c));
    if (c.messages > 0) {
      log_lo = std::min(log_lo, c.first_log_time_ns);
      log_hi = std::max(log_hi, c.last_log_time_ns);
    }
  }
  f.duration_wall_s = log_hi >= log_lo ? static_cast<double>(log_hi - log_lo) * 1e-9 : 0.0;
  if (!s.attitude_error.empty()) {
    f.attitude = attitude_figures(s.attitude_error, t_first + 0.5 * f.duration_sim_s);
  }
  if (!s.truth.empty()) {
    f.final_energy_drift = s.truth.back().energy_drift;
    double energy = 0.0;
    double momentum = 0.0;
    for (const TruthRow& row : s.truth) {
      energy = std::max(energy, std::abs(row.energy_drift));  // NaN (E₀ = 0) never wins
      momentum = std::max(momentum, row.momentum_drift);
    }
    f.max_abs_energy_drift = std::isnan(s.truth.back().energy_drift) ? kNaN : energy;
    f.max_momentum_drift = std::isnan(s.truth.back().momentum_drift) ? kNaN : momentum;
    if (!std::isnan(s.truth.back().pointing_error_rad)) {
      f.final_pointing_rad = s.truth.back().pointing_error_rad;
    }
  }
  f.residuals = residual_figures(s.residuals);
  return f;
}

}  // namespace qvsim::report
