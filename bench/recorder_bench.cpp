// Recorder throughput on loopback (docs/performance.md, "Recording"): how many TruthState samples
// per second a RecorderService takes from a reliable keep-all writer (the lockstep QoS the demo
// records with) into an MCAP file with zero loss, as a ratio to a plain typed reader of the same
// vendor measured in the same run. Both receivers are a second participant in this process;
// the writer publishes N samples as fast as reliable flow control lets it.
//
// Each repeat measures the plain reader and then the recorder with every chunk compression
// (none, zstd, lz4) back to back, so a change of machine load hits them alike; the table gives
// each compression's median ratio and the median size of its file.
//
//   build/bin/recorder_bench [--samples N] [--repeats R] [--vendor fastdds|cyclone]
//
// Network rule: every participant binds to loopback (the BusConfig default); domains 230–232.
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "bus/bus.hpp"
#include "recorder/recorder_service.hpp"

namespace {

using namespace qvsim;
using Clock = std::chrono::steady_clock;

bus::BusConfig config(bus::BackendKind backend, std::uint32_t domain, const char* service) {
  bus::BusConfig c;
  c.backend = backend;
  c.domain_id = domain;
  c.service = service;
  c.qos_set = bus::QosSet::lockstep;
  return c;
}

// A tumbling body's state: every double changes from sample to sample in its low bits, as in a
// real run, so a compressor finds only what it would find there (constant zeros would flatter it).
messages::TruthState sample(std::uint64_t k) {
  const double t = 0.01 * static_cast<double>(k);
  messages::TruthState s;
  s.header.tick = k;
  s.header.sim_time_s = t;
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.81).normalized();
  const double angle = 0.31 * t;
  const Eigen::Vector3d v = axis * std::sin(angle / 2);
  s.q_BN = Eigen::Vector4d(v.x(), v.y(), v.z(), std::cos(angle / 2));
  s.omega_BN_B = 0.31 * axis + 1e-4 * Eigen::Vector3d(std::sin(3 * t), std::cos(5 * t), std::sin(7 * t));
  s.h_wheels_B = 0.02 * Eigen::Vector3d(std::sin(0.1 * t), std::cos(0.13 * t), std::sin(0.17 * t));
  s.energy_J = 0.5 * s.omega_BN_B.squaredNorm() * 0.05;
  s.H_N = Eigen::Vector3d(0.0155, -0.0258, 0.0418) + 1e-9 * Eigen::Vector3d::Constant(std::sin(t));
  s.newton_iterations = 2 + static_cast<std::uint32_t>(k % 3);
  return s;
}

struct Throughput final {
  double samples_per_s = 0;
  double mb_per_s = 0;
  std::uint64_t received = 0;
  std::uint64_t lost = 0;     ///< accepted by the writer, not in the file
  std::uint64_t refused = 0;  ///< writes that timed out under flow control (never sent)
  std::uint64_t file_bytes = 0;
};

/// The DDS baseline: a raw reader of the same vendor that only counts what arrives (no decoding,
/// no file), so the ratio is the recorder's own cost.
Throughput plain(bus::BackendKind backend, std::uint32_t domain, std::uint64_t n) {
  const bus::Bus out(config(backend, domain, "writer"));
  const bus::Bus in(config(backend, domain, "reader"));
  std::atomic<std::uint64_t> got{0};
  std::atomic<std::uint64_t> bytes{0};
  bus::RawReader reader = in.raw_reader(bus::TopicId::state, [&](std::span<const std::uint8_t> cdr) {
    bytes += cdr.size();
    ++got;
  });
  auto writer = out.writer<messages::TruthState>();
  writer.wait_for_readers(1, std::chrono::seconds(10));
  reader.wait_for_writers(1, std::chrono::seconds(10));
  const auto t0 = Clock::now();
  std::uint64_t sent = 0;
  for (std::uint64_t k = 0; k < n; ++k) {
    sent += writer.write(sample(k)) ? 1 : 0;
  }
  while (got < sent && Clock::now() - t0 < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  return Throughput{static_cast<double>(got) / s, static_cast<double>(bytes) / s / 1e6, got, sent - got, n - sent};
}

/// A RecorderService as the receiver, writing an MCAP file.
Throughput recorded(bus::BackendKind backend, std::uint32_t domain, std::uint64_t n, const std::filesystem::path& file,
                    mcap::Compression compression) {
  const bus::Bus out(config(backend, domain, "writer"));
  const bus::Bus in(config(backend, domain, "recorder"));
  services::RecorderOptions options;
  options.file = file;
  options.drain_quiet = std::chrono::milliseconds(1000);  // room for reliable repairs
  options.writer.compression = compression;
  services::RecorderService recorder(in, std::make_shared<spdlog::logger>("recorder", std::make_shared<spdlog::sinks::null_sink_mt>()),
                                     options);
  auto writer = out.writer<messages::TruthState>();
  writer.wait_for_readers(1, std::chrono::seconds(10));
  std::stop_source stop;
  services::RecorderSummary summary;
  const auto t0 = Clock::now();
  std::jthread thread([&] { summary = recorder.run(stop.get_token()); });
  std::uint64_t sent = 0;  // a reliable write may time out (100 ms) when the recorder holds back
  for (std::uint64_t k = 0; k < n; ++k) {
    sent += writer.write(sample(k)) ? 1 : 0;
  }
  // On stop the recorder drains until nothing has arrived for drain_quiet, then closes the file;
  // that last quiet wait is not recording time.
  stop.request_stop();
  thread.join();
  const double s = std::chrono::duration<double>(Clock::now() - t0).count() -
                   std::chrono::duration<double>(options.drain_quiet).count();  // the final quiet wait
  const auto& t = summary.topics.at("qvsim/state");
  return Throughput{static_cast<double>(t.messages) / s, static_cast<double>(t.bytes) / s / 1e6, t.messages,
                    t.lost + (sent - std::min(sent, t.messages)), n - sent, std::filesystem::file_size(file)};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t n = 20000;
  int repeats = 3;
  std::vector<bus::BackendKind> vendors = {bus::BackendKind::fastdds, bus::BackendKind::cyclone};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--samples") {
      n = std::strtoull(argv[i + 1], nullptr, 10);
    } else if (flag == "--repeats") {
      repeats = std::atoi(argv[i + 1]);
    } else if (flag == "--vendor") {  // one vendor only (e.g. under perf)
      const std::optional<bus::BackendKind> kind = bus::backend_from_name(argv[i + 1]);
      if (!kind || *kind == bus::BackendKind::inproc) {
        std::fprintf(stderr, "recorder_bench: --vendor fastdds|cyclone\n");
        return 2;
      }
      vendors = {*kind};
    }
  }
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "qvsim_recorder_bench.mcap";
  std::printf("recorder throughput, %llu TruthState samples per run, median of %d (lockstep QoS: reliable keep-all)\n",
              static_cast<unsigned long long>(n), repeats);
  std::printf("%-8s %-6s %14s %14s %10s %8s %12s %8s %8s\n", "vendor", "chunks", "plain [1/s]", "recorder [1/s]",
              "MB/s", "ratio", "file [bytes]", "lost", "refused");
  constexpr std::array kCompressions = {mcap::Compression::none, mcap::Compression::zstd, mcap::Compression::lz4};
  for (const bus::BackendKind backend : vendors) {
    const std::uint32_t domain = backend == bus::BackendKind::fastdds ? 230 : 231;
    std::vector<double> p;
    std::array<std::vector<double>, kCompressions.size()> r, mb, size;
    std::array<std::uint64_t, kCompressions.size()> lost{}, refused{};
    for (int k = 0; k < repeats; ++k) {
      p.push_back(plain(backend, domain, n).samples_per_s);
      for (std::size_t c = 0; c < kCompressions.size(); ++c) {
        const Throughput b = recorded(backend, domain, n, file, kCompressions[c]);
        r[c].push_back(b.samples_per_s);
        mb[c].push_back(b.mb_per_s);
        size[c].push_back(static_cast<double>(b.file_bytes));
        lost[c] += b.lost;
        refused[c] += b.refused;
      }
    }
    for (std::size_t c = 0; c < kCompressions.size(); ++c) {
      std::printf("%-8s %-6s %14.0f %14.0f %10.2f %8.2f %12.0f %8llu %8llu\n",
                  std::string(bus::backend_name(backend)).c_str(),
                  std::string(mcap::compression_config_name(kCompressions[c])).c_str(), median(p), median(r[c]),
                  median(mb[c]), median(r[c]) / median(p), median(size[c]), static_cast<unsigned long long>(lost[c]),
                  static_cast<unsigned long long>(refused[c]));
    }
  }
  std::filesystem::remove(file);
  return 0;
}
