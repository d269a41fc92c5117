#pragma once
// Shared fixtures of the MCAP tests: temporary directories, deterministic payloads, and a
// sample recording whose every message the test knows independently of the file.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "mcap/chunk_compression.hpp"
#include "mcap/crc32.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_records.hpp"
#include "mcap/mcap_writer.hpp"

namespace qvsim::mcap::test {

/// A fresh directory under the system temp dir, removed with everything in it on destruction.
class TempDir final {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("qvsim_mcap_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline Bytes read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Writes a new file (removing any old one first: truncating a file with data makes ext4 flush it
/// to disk on close, which costs milliseconds per call in the byte-by-byte tests).
inline void write_bytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::filesystem::remove(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

/// Payload of message i: 8..71 bytes, every byte a function of (i, position).
inline Bytes payload(std::uint64_t i) {
  Bytes b(8 + i % 64);
  for (std::size_t k = 0; k < b.size(); ++k) {
    b[k] = static_cast<std::uint8_t>(i * 131 + k * 17 + (i >> 8));
  }
  return b;
}

inline const std::string kHeaderIdl =
    "module qvsim { module msg {\n"
    "  @final struct Header { unsigned long long seq; unsigned long long tick; double sim_time_s;\n"
    "                         long long wall_time_ns; string<32> source; };\n";

/// One topic of the sample recording: its schema (omgidl) and its message encoding (cdr).
struct SampleTopic final {
  std::string topic;
  std::string type_name;
  std::string idl;
};

inline std::vector<SampleTopic> sample_topics() {
  return {
      {"/qvsim/truth_state", "qvsim::msg::TruthState",
       kHeaderIdl + "  @final struct TruthState { Header header; double q_BN[4]; double omega_BN_B[3]; };\n}; };\n"},
      {"/qvsim/gyro", "qvsim::msg::GyroMeasurement",
       kHeaderIdl + "  @final struct GyroMeasurement { Header header; double omega_BN_B[3]; };\n}; };\n"},
      {"/qvsim/estimate", "qvsim::msg::AttitudeEstimate",
       kHeaderIdl + "  @final struct AttitudeEstimate { Header header; double q_BN[4]; double P[36]; };\n}; };\n"},
  };
}

inline std::vector<Metadata> sample_metadata() {
  return {
      {"scenario", {{"name", "tumbling_3u"}, {"text", "duration_s: 60\nseed: 7\ninertia: [0.05, 0.05, 0.01]\n"}}},
      {"versions", {{"qvsim", "0.1.0"}, {"mcap_spec", "0"}}},
  };
}

inline constexpr std::uint64_t kT0Ns = 1'700'000'000'000'000'000ULL;

/// What write_sample() wrote, as the test expects to read it back.
struct Sample final {
  std::vector<Schema> schemas;    ///< ids 1..3, in topic order
  std::vector<Channel> channels;  ///< ids 1..3, channel k uses schema k
  std::vector<Metadata> metadata;
  std::vector<Message> messages;  ///< in write order
  std::vector<std::filesystem::path> paths;  ///< the files written (more than one when splitting)
};

/// Message i of the sample: channel 1 + i % 3, per-channel sequence, log times 1 ms apart
/// (strictly increasing per channel), publish time up to 6 us earlier.
inline Message sample_message(std::uint64_t i) {
  Message m;
  m.channel_id = static_cast<ChannelId>(1 + i % 3);
  m.sequence = static_cast<std::uint32_t>(i / 3);
  m.log_time_ns = kT0Ns + i * 1'000'000;
  m.publish_time_ns = m.log_time_ns - 1000 * (i % 7);
  m.data = payload(i);
  return m;
}

/// Registers the sample's schemas, channels and metadata on `w` and returns their expected records.
inline Sample register_sample(McapWriter& w) {
  Sample s;
  for (const SampleTopic& t : sample_topics()) {
    const SchemaId sid = w.add_omgidl_schema(t.type_name, t.idl);
    const ChannelId cid = w.add_channel(t.topic, sid, "cdr", {{"qos", "reliable"}});
    s.schemas.push_back(Schema{sid, t.type_name, "omgidl", Bytes(t.idl.begin(), t.idl.end())});
    s.channels.push_back(Channel{cid, sid, t.topic, "cdr", {{"qos", "reliable"}}});
  }
  for (const Metadata& m : sample_metadata()) {
    w.write_metadata(m.name, m.metadata);
    s.metadata.push_back(m);
  }
  return s;
}

/// Writes the sample with `n` messages to `path` and closes the file.
inline Sample write_sample(const std::filesystem::path& path, WriterOptions options, std::uint64_t n) {
  McapWriter w(path, options);
  Sample s = register_sample(w);
  for (std::uint64_t i = 0; i < n; ++i) {
    Message m = sample_message(i);
    w.write_message(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
    s.messages.push_back(std::move(m));
  }
  w.close();
  s.paths = w.paths();
  return s;
}

/// Options for fast tests: no fsync, a size trigger only (no time-dependent chunking).
inline WriterOptions fast_options(std::uint64_t chunk_size_bytes) {
  WriterOptions o;
  o.chunk_size_bytes = chunk_size_bytes;
  o.flush_period = std::chrono::hours(1);
  o.fsync = false;
  return o;
}

/// Writes to `to` the first bytes of `from` up to `into` bytes into its chunk number `chunk`
/// (0-based, from `from`'s summary), as a kill leaves a file; returns that chunk's index.
inline ChunkIndex write_cut_in_chunk(const std::filesystem::path& from, const std::filesystem::path& to,
                                     std::size_t chunk, std::uint64_t into) {
  const ChunkIndex ci = McapReader(from).read_summary().value().chunk_indexes.at(chunk);
  Bytes b = read_bytes(from);
  b.resize(ci.chunk_start_offset + into);
  write_bytes(to, b);
  return ci;
}

/// How many messages the chunks before chunk number `chunk` of `path` hold.
inline std::size_t messages_before_chunk(const std::filesystem::path& path, std::size_t chunk) {
  McapReader reader(path);
  const Summary summary = reader.read_summary().value();
  std::size_t n = 0;
  for (std::size_t i = 0; i < chunk; ++i) {
    n += reader.read_chunk_messages(summary.chunk_indexes.at(i)).size();
  }
  return n;
}

/// A hand-built file: magic and Header, then the records and chunks as given, then DataEnd,
/// Footer (no summary) and magic on bytes(). For what the writer never writes (records of
/// unknown opcodes, several channels on one topic, chunks another tool packed).
class FileBuilder final {
 public:
  FileBuilder() : bytes_(kMagic.begin(), kMagic.end()) { append_record(bytes_, Header{"", "hand-made"}); }
  FileBuilder& record(const Record& r) {
    append_record(bytes_, r);
    return *this;
  }
  /// One Chunk of `records`, compressed with `c`, its time range that of its messages.
  FileBuilder& chunk(const std::vector<Record>& records, Compression c = Compression::none) {
    Bytes run;
    std::uint64_t start = 0, end = 0;
    bool any = false;
    for (const Record& r : records) {
      append_record(run, r);
      if (const auto* m = std::get_if<Message>(&r)) {
        start = any ? std::min(start, m->log_time_ns) : m->log_time_ns;
        end = any ? std::max(end, m->log_time_ns) : m->log_time_ns;
        any = true;
      }
    }
    append_record(bytes_, Chunk{start, end, run.size(), crc32(run), std::string(compression_name(c)),
                                compress_records(c, run)});
    return *this;
  }
  Bytes bytes() const {
    Bytes b = bytes_;
    append_record(b, DataEnd{0});
    append_record(b, Footer{0, 0, 0});
    b.insert(b.end(), kMagic.begin(), kMagic.end());
    return b;
  }
  void write(const std::filesystem::path& path) const { write_bytes(path, bytes()); }

 private:
  Bytes bytes_;
};

}  // namespace qvsim::mcap::test
