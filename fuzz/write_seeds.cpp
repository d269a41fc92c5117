// Writes the binary seed corpora of the fuzzers (fuzz/corpus/<target>/): for each topic one valid
// sample and a few single-field corruptions of it in the message fuzzers' field encoding, and
// for the MCAP targets a small recording made by our McapWriter, closed and unfinished, and a
// hand-built file with what other writers put in theirs. The
// committed files are this program's output (regenerate: qvsim_fuzz_seeds fuzz/corpus).
//   usage: qvsim_fuzz_seeds DIR
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "message_codec.hpp"
#include "mcap/chunk_compression.hpp"
#include "mcap/crc32.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"

namespace {

namespace fs = std::filesystem;
namespace msg = qvsim::messages;
using qvsim::fuzz::FieldWriter;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void save(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

template <class M>
void save_message(const fs::path& dir, const std::string& name, const M& m) {
  FieldWriter w;
  qvsim::fuzz::write(w, m);
  save(dir / name, w.bytes());
}

msg::Header header(std::uint64_t seq, const std::string& source) {
  return {seq, 100 * seq, 0.01 * static_cast<double>(100 * seq), 1'750'000'000'000'000'000 + 1'000'000 * static_cast<std::int64_t>(seq), source};
}

void message_seeds(const fs::path& root) {
  msg::TruthState truth;
  truth.header = header(3, "dynamics");
  truth.q_BN = qvsim::physics::quat_from_xyzw(0.0, 0.0, std::sin(0.25), std::cos(0.25));
  truth.omega_BN_B = {0.05, -0.04, 0.03};
  truth.h_wheels_B = {0.1, 0.0, -0.2};
  truth.energy_J = 0.5 * (10 * 0.05 * 0.05 + 12 * 0.04 * 0.04 + 8 * 0.03 * 0.03);
  truth.H_N = {0.6, -0.48, 0.04};
  truth.newton_iterations = 3;
  const fs::path t = root / "truth_state_validator";
  save_message(t, "valid", truth);
  msg::TruthState bad = truth;
  bad.omega_BN_B.x() = kNaN;
  save_message(t, "nan_rate", bad);
  bad = truth;
  bad.q_BN.coeffs() *= 1.001;
  save_message(t, "non_unit_q", bad);
  bad = truth;
  bad.has_damper = true;
  bad.omega_DN_B = {0.05, -0.04, 0.03};
  save_message(t, "with_damper", bad);

  msg::VectorMeasurement vec;
  vec.header = header(5, "sensors");
  vec.sensor_id = 1;
  vec.r_N = {1.0, 0.0, 0.0};
  vec.b_B = {0.87, -0.48, 0.01};
  vec.sigma = 0.005;
  const fs::path v = root / "vector_measurement_validator";
  save_message(v, "valid", vec);
  msg::VectorMeasurement vbad = vec;
  vbad.r_N = {1e300, 1e300, 0.0};
  save_message(v, "huge_reference", vbad);
  vbad = vec;
  vbad.sigma = 2.0;
  save_message(v, "sigma_beyond_reference", vbad);

  msg::GyroMeasurement gyro;
  gyro.header = header(7, "sensors");
  gyro.omega_m_B = {0.05, -0.04, 0.03};
  gyro.sigma_v = 1e-4 * std::sqrt(0.1);
  gyro.sigma_u = 1e-6;
  const fs::path g = root / "gyro_measurement_validator";
  save_message(g, "valid", gyro);
  msg::GyroMeasurement gbad = gyro;
  gbad.sigma_u = -1.0;
  save_message(g, "negative_sigma", gbad);

  msg::AttitudeEstimate est;
  est.header = header(11, "estimator");
  est.q_BN = truth.q_BN;
  est.omega_BN_B = truth.omega_BN_B;
  est.covariance = Eigen::MatrixXd::Identity(6, 6) * 1e-4;
  est.covariance(0, 1) = est.covariance(1, 0) = 5e-5;
  est.last_nis = 2.5;
  est.nis_dof = 3;
  est.updates = 4;
  est.measurements_used = 8;
  const fs::path e = root / "attitude_estimate_validator";
  save_message(e, "valid", est);
  msg::AttitudeEstimate ebad = est;
  ebad.covariance = Eigen::MatrixXd::Identity(9, 9);
  ebad.covariance(0, 1) = ebad.covariance(1, 0) = 0.8;
  ebad.covariance(0, 2) = ebad.covariance(2, 0) = 0.8;
  ebad.covariance(1, 2) = ebad.covariance(2, 1) = -0.8;
  save_message(e, "indefinite_9x9", ebad);
  ebad = est;
  ebad.covariance = Eigen::MatrixXd::Identity(6, 6) * 1e300;
  ebad.covariance(3, 4) = ebad.covariance(4, 3) = 1.5e300;
  save_message(e, "huge_correlation", ebad);

  msg::ActuatorCommand cmd;
  cmd.header = header(13, "controller");
  cmd.apply_tick = cmd.header.tick + 1;
  cmd.wheel_torques = Eigen::Vector3d(0.01, -0.02, 0.005);
  const fs::path c = root / "actuator_command_validator";
  save_message(c, "valid", cmd);
  msg::ActuatorCommand cbad = cmd;
  cbad.wheel_torques = Eigen::VectorXd::Constant(13, 0.01);
  save_message(c, "thirteen_wheels", cbad);

  msg::ServiceStatus status;
  status.header = header(17, "controller");
  status.mode = msg::ServiceMode::running;
  status.heartbeat = 17;
  status.ticks = 1700;
  status.tick_jitter_rms_s = 1e-4;
  status.tick_jitter_max_s = 5e-4;
  const fs::path s = root / "service_status_validator";
  save_message(s, "valid", status);
  msg::ServiceStatus sbad = status;
  sbad.mode = static_cast<msg::ServiceMode>(6);
  save_message(s, "unknown_mode", sbad);

  msg::Event event;
  event.header = header(19, "controller");
  event.kind = msg::EventKind::mode_change;
  event.severity = msg::Severity::info;
  event.old_mode = msg::ServiceMode::starting;
  event.new_mode = msg::ServiceMode::running;
  event.text = "detumble complete; pointing";
  const fs::path ev = root / "event_validator";
  save_message(ev, "valid", event);
  msg::Event evbad = event;
  evbad.text = std::string(256, 'x');
  save_message(ev, "longest_text", evbad);
  evbad.text = std::string("bell\a");
  save_message(ev, "control_character", evbad);

  msg::FaultCommand fault;
  fault.header = header(23, "operator");
  fault.fault_id = 1;
  fault.target = "sensors";
  fault.topic = "qvsim/measurement/vector";
  fault.kind = msg::FaultKind::drop;
  fault.probability = 0.25;
  fault.start_tick = 1000;
  fault.duration_ticks = 500;
  const fs::path f = root / "fault_command_validator";
  save_message(f, "valid", fault);
  msg::FaultCommand fbad = fault;
  fbad.probability = 1.5;
  save_message(f, "probability_above_one", fbad);
  fbad = fault;
  fbad.delay_s = 0.5;  // a number the kind does not read
  save_message(f, "delay_on_a_drop", fbad);
  msg::FaultCommand loss = fault;
  loss.kind = msg::FaultKind::loss;
  loss.topic.clear();
  loss.peer = "estimator";
  save_message(f, "valid_loss", loss);
}

std::vector<std::uint8_t> read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Two topics, a metadata record, messages in three small chunks; `close` false leaves the
/// file as a killed recorder would (no summary, no footer).
std::vector<std::uint8_t> recording(const fs::path& scratch, bool close,
                                    qvsim::mcap::Compression compression = qvsim::mcap::Compression::none) {
  using namespace qvsim::mcap;
  WriterOptions o;
  o.compression = compression;
  o.chunk_size_bytes = 120;
  o.flush_period = std::chrono::hours(1);
  o.fsync = false;
  McapWriter w(scratch, o);
  const SchemaId schema = w.add_omgidl_schema("qvsim::msg::Tick", "module qvsim { module msg { @final struct Tick { unsigned long long tick; }; }; };");
  const ChannelId a = w.add_channel("qvsim/state", schema, "cdr", {{"qos", "reliable"}});
  const ChannelId b = w.add_channel("qvsim/command", schema);
  w.write_metadata("scenario", {{"name", "seed"}});
  for (std::uint64_t i = 0; i < 6; ++i) {
    const std::vector<std::uint8_t> payload(8, static_cast<std::uint8_t>(i));
    w.write_message(i % 2 == 0 ? a : b, static_cast<std::uint32_t>(i), 1'750'000'000'000'000'000 + i * 1'000'000,
                    1'750'000'000'000'000'000 + i * 1'000'000 - 500, payload);
  }
  if (close) {
    w.close();
    return read_all(scratch);
  }
  w.flush();
  std::vector<std::uint8_t> bytes = read_all(scratch);
  bytes.resize(bytes.size() - 7);  // the last chunk cut short, as by a kill during its write
  return bytes;
}

/// The closed recording with every CRC field set to 0 ("not computed"), record by record as the
/// reader returns them, so mutations inside chunks and the summary are not all stopped by a CRC.
std::vector<std::uint8_t> without_crcs(const fs::path& scratch) {
  using namespace qvsim::mcap;
  std::vector<std::uint8_t> out(kMagic.begin(), kMagic.end());
  McapReader reader(scratch);
  while (std::optional<RecordAt> r = reader.next()) {
    if (r->in_chunk) {
      continue;
    }
    if (auto* chunk = std::get_if<Chunk>(&r->record)) {
      chunk->uncompressed_crc = 0;
    } else if (auto* end = std::get_if<DataEnd>(&r->record)) {
      end->data_section_crc = 0;
    } else if (auto* footer = std::get_if<Footer>(&r->record)) {
      footer->summary_crc = 0;
    }
    append_record(out, r->record);
  }
  out.insert(out.end(), kMagic.begin(), kMagic.end());
  return out;
}

/// mcap_chunk_fuzzer's input (mcap_chunk_fuzzer.cpp): codec byte, declared size, stored bytes.
std::vector<std::uint8_t> chunk_input(std::uint8_t codec, std::uint64_t declared, std::span<const std::uint8_t> stored) {
  std::vector<std::uint8_t> out{codec};
  for (int i = 0; i < 8; ++i) {
    out.push_back(static_cast<std::uint8_t>(declared >> (8 * i)));
  }
  out.insert(out.end(), stored.begin(), stored.end());
  return out;
}

/// Each codec's frame of a small chunk's records, with its true size, one too small, and one
/// far beyond the bound.
void chunk_seeds(const fs::path& dir) {
  using namespace qvsim::mcap;
  Bytes records;
  append_record(records, Schema{1, "qvsim::msg::Tick", "omgidl", Bytes(40, 'x')});
  append_record(records, Channel{1, 1, "qvsim/state", "cdr", {{"qos", "reliable"}}});
  for (std::uint32_t i = 0; i < 8; ++i) {
    append_record(records, Message{1, i, 1000 + i, 999 + i, Bytes(16, static_cast<std::uint8_t>(i))});
  }
  for (const auto& [codec, c] : {std::pair{std::uint8_t{0}, Compression::zstd}, std::pair{std::uint8_t{1}, Compression::lz4}}) {
    const std::string name(compression_name(c));
    const Bytes packed = compress_records(c, records);
    save(dir / (name + "_valid"), chunk_input(codec, records.size(), packed));
    save(dir / (name + "_short"), chunk_input(codec, records.size() - 1, packed));
    save(dir / (name + "_huge"), chunk_input(codec, std::uint64_t{1} << 40, packed));
  }
}

/// What other writers put in files and ours does not: two channels on one topic, an attachment,
/// records of unknown opcodes inside and outside a chunk.
std::vector<std::uint8_t> other_writers_file() {
  using namespace qvsim::mcap;
  Bytes b(kMagic.begin(), kMagic.end());
  append_record(b, Header{"", "seed"});
  append_record(b, Schema{1, "qvsim::msg::Tick", "omgidl", Bytes(40, 'x')});
  append_record(b, Channel{1, 1, "qvsim/state", "cdr", {{"publisher", "a"}}});
  append_record(b, Channel{2, 1, "qvsim/state", "cdr", {{"publisher", "b"}}});
  append_record(b, OpaqueRecord{0x80, {1, 2, 3}});
  Bytes records;
  for (std::uint32_t i = 0; i < 4; ++i) {
    append_record(records,
                  Message{static_cast<ChannelId>(1 + i % 2), i, 1000 + i, 999 + i, Bytes(8, static_cast<std::uint8_t>(i))});
  }
  append_record(records, OpaqueRecord{0x42, {7}});
  append_record(b, Chunk{1000, 1003, records.size(), crc32(records), "", records});
  Attachment a{5, 6, "calibration.yaml", "application/yaml", Bytes(12, 'y'), 0};
  a.crc = attachment_crc(a);
  append_record(b, a);
  append_record(b, Metadata{"scenario", {{"name", "seed"}}});
  append_record(b, DataEnd{0});
  append_record(b, Footer{0, 0, 0});
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  return b;
}

void mcap_seeds(const fs::path& root) {
  const fs::path scratch = fs::temp_directory_path() / ("qvsim_fuzz_seed_" + std::to_string(::getpid()) + ".mcap");
  const std::vector<std::uint8_t> unfinished = recording(scratch, false);
  const std::vector<std::uint8_t> closed = recording(scratch, true);
  const std::vector<std::uint8_t> no_crc = without_crcs(scratch);
  using namespace qvsim::mcap;
  std::vector<std::pair<std::string, std::vector<std::uint8_t>>> compressed;
  for (const Compression c : {Compression::zstd, Compression::lz4}) {
    const std::string name(compression_name(c));
    compressed.emplace_back(name + "_unfinished.mcap", recording(scratch, false, c));
    compressed.emplace_back(name + "_closed.mcap", recording(scratch, true, c));
    compressed.emplace_back(name + "_no_crc.mcap", without_crcs(scratch));
  }
  fs::remove(scratch);
  for (const char* target : {"mcap_reader", "mcap_recover"}) {
    save(root / target / "closed.mcap", closed);
    save(root / target / "unfinished.mcap", unfinished);
    save(root / target / "no_crc.mcap", no_crc);
    save(root / target / "other_writers.mcap", other_writers_file());
    for (const auto& [name, bytes] : compressed) {
      save(root / target / name, bytes);
    }
  }
  chunk_seeds(root / "mcap_chunk");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: qvsim_fuzz_seeds DIR\n");
    return 2;
  }
  try {
    message_seeds(argv[1]);
    mcap_seeds(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
