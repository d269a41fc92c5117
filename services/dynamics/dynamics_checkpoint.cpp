#include "dynamics/dynamics_checkpoint.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace qvsim::services {
namespace {

constexpr const char* kVersion = "qvsim-dynamics-checkpoint 1";

std::string hex(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%a", x);
  return buffer;
}

std::string hex_list(const double* data, Eigen::Index n) {
  std::ostringstream out;
  out << n;
  for (Eigen::Index i = 0; i < n; ++i) {
    out << ' ' << hex(data[i]);
  }
  return out.str();
}

/// "n v1 .. vn" → the n values.
std::vector<double> parse_list(const std::string& key, const std::string& text) {
  std::istringstream in(text);
  std::size_t n = 0;
  if (!(in >> n)) {
    throw std::runtime_error("checkpoint: bad count for " + key);
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) {
    std::string word;
    if (!(in >> word)) {
      throw std::runtime_error("checkpoint: " + key + " has fewer than " + std::to_string(n) + " values");
    }
    char* end = nullptr;
    out.push_back(std::strtod(word.c_str(), &end));  // strtod reads %a's hexadecimal form exactly
    if (end != word.c_str() + word.size()) {
      throw std::runtime_error("checkpoint: bad number '" + word + "' in " + key);
    }
  }
  return out;
}

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

template <int N>
Eigen::Matrix<double, N, 1> fixed(const std::string& key, const std::vector<double>& v) {
  if (v.size() != static_cast<std::size_t>(N)) {
    throw std::runtime_error("checkpoint: " + key + " needs " + std::to_string(N) + " values");
  }
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(v.data());
}

}  // namespace

std::string checkpoint_path(const std::string& dir) { return (std::filesystem::path(dir) / "dynamics.checkpoint").string(); }

void write_checkpoint(const std::string& dir, const DynamicsCheckpoint& c) {
  const std::string path = checkpoint_path(dir);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << kVersion << "\n"
        << "scenario_sha256 " << c.scenario_sha256 << "\n"
        << "tick " << c.tick << "\n"
        << "t_s " << hex(c.state.t_s) << "\n"
        << "q_BN_xyzw " << hex_list(c.state.q_BN.coeffs().data(), 4) << "\n"
        << "omega_BN_B " << hex_list(c.state.omega_BN_B.data(), 3) << "\n"
        << "omega_DN_B " << hex_list(c.state.omega_DN_B.data(), 3) << "\n"
        << "wheel_momenta " << hex_list(c.wheel_momenta_N_m_s.data(), c.wheel_momenta_N_m_s.size()) << "\n"
        << "held_wheel_torques " << hex_list(c.held_wheel_torques_N_m.data(), c.held_wheel_torques_N_m.size()) << "\n"
        << "held_torque_B " << hex_list(c.held_torque_B_N_m.data(), 3) << "\n"
        << "last_fresh_tick " << c.last_fresh_tick << "\n"
        << "stale " << (c.stale ? 1 : 0) << "\n";
    if (c.integrator) {
      const physics::VariationalIntegrator::Carry& v = *c.integrator;
      out << "vi_p_B " << hex_list(v.p_B.data(), 3) << "\n"
          << "vi_pi_B " << hex_list(v.pi_B.data(), 3) << "\n"
          << "vi_phi " << hex_list(v.phi.data(), 3) << "\n"
          << "vi_gamma " << hex_list(v.gamma.data(), 3) << "\n"
          << "vi_h_last_s " << hex(v.h_last_s) << "\n";
    }
    if (c.truth_digest) {
      out << "truth_digest " << Sha256::to_text(*c.truth_digest) << "\n";
    }
    out << "end\n";
    if (!out.flush()) {
      throw std::runtime_error("cannot write " + tmp);
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
  }
}

std::optional<DynamicsCheckpoint> read_checkpoint(const std::string& dir) {
  const std::string path = checkpoint_path(dir);
  std::ifstream in(path);
  if (!in) {
    return std::nullopt;
  }
  std::string line;
  if (!std::getline(in, line) || line != kVersion) {
    throw std::runtime_error(path + ": not a " + std::string(kVersion) + " file");
  }
  std::map<std::string, std::string> fields;
  while (std::getline(in, line) && line != "end") {
    const std::size_t space = line.find(' ');
    if (space == std::string::npos) {
      throw std::runtime_error(path + ": bad line '" + line + "'");
    }
    fields[line.substr(0, space)] = line.substr(space + 1);
  }
  if (line != "end") {
    throw std::runtime_error(path + ": truncated");
  }
  const auto field = [&](const std::string& key) -> const std::string& {
    const auto it = fields.find(key);
    if (it == fields.end()) {
      throw std::runtime_error(path + ": no " + key);
    }
    return it->second;
  };
  DynamicsCheckpoint c;
  c.scenario_sha256 = field("scenario_sha256");
  c.tick = std::stoull(field("tick"));
  c.state.t_s = std::strtod(field("t_s").c_str(), nullptr);
  const Eigen::Vector4d q = fixed<4>("q_BN_xyzw", parse_list("q_BN_xyzw", field("q_BN_xyzw")));
  c.state.q_BN.coeffs() = q;  // Eigen's coeffs() are (x, y, z, w)
  c.state.omega_BN_B = fixed<3>("omega_BN_B", parse_list("omega_BN_B", field("omega_BN_B")));
  c.state.omega_DN_B = fixed<3>("omega_DN_B", parse_list("omega_DN_B", field("omega_DN_B")));
  c.wheel_momenta_N_m_s = to_vector(parse_list("wheel_momenta", field("wheel_momenta")));
  c.held_wheel_torques_N_m = to_vector(parse_list("held_wheel_torques", field("held_wheel_torques")));
  c.held_torque_B_N_m = fixed<3>("held_torque_B", parse_list("held_torque_B", field("held_torque_B")));
  c.last_fresh_tick = std::stoull(field("last_fresh_tick"));
  c.stale = field("stale") == "1";
  if (fields.contains("vi_p_B")) {
    physics::VariationalIntegrator::Carry v;
    v.p_B = fixed<3>("vi_p_B", parse_list("vi_p_B", field("vi_p_B")));
    v.pi_B = fixed<3>("vi_pi_B", parse_list("vi_pi_B", field("vi_pi_B")));
    v.phi = fixed<3>("vi_phi", parse_list("vi_phi", field("vi_phi")));
    v.gamma = fixed<3>("vi_gamma", parse_list("vi_gamma", field("vi_gamma")));
    v.h_last_s = std::strtod(field("vi_h_last_s").c_str(), nullptr);
    c.integrator = v;
  }
  if (const auto it = fields.find("truth_digest"); it != fields.end()) {
    try {
      c.truth_digest = Sha256::from_text(it->second);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(path + ": truth_digest: " + e.what());
    }
  }
  return c;
}

}  // namespace qvsim::services
