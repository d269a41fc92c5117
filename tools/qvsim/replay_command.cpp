#include "replay_command.hpp"

#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <sstream>
#include <stop_token>
#include <thread>

#include "bus/bus.hpp"
#include "cli_args.hpp"
#include "common/service_main.hpp"
#include "recorder/replayer.hpp"

namespace qvsim::cli {
namespace {

constexpr FlagSpec kFlags[] = {
    {"--rate", "X", "speed relative to the recording (default 1; 0 = as fast as possible)"},
    {"--topics", "LIST", "comma-separated topics (default: all; 'measurements' = both measurement topics)"},
    {"--dds", "fastdds|cyclone|inproc", "backend (default fastdds)"},
    {"--domain", "N", "DDS domain id (default 0)"},
    {"--interfaces", "ADDR,...", "addresses to bind (default 127.0.0.1)"},
    {"--wait-readers", "N", "first wait up to 30 s until each topic has N matched readers"},
    {"--tolerant", "", "replay the readable prefix of a cut file (default: refuse it)"},
    {"--secure", "DIR", "DDS Security with the keystore DIR (qvsim keystore init); needs --identity"},
    {"--identity", "NAME", "the keystore identity to publish as: its grant must cover the topics (e.g. sensors "
                           "with --topics measurements)"},
    {"--help", "", "this text"},
};
constexpr const char* kUsageHead = "usage: qvsim replay FILE.mcap [flags]\n\nflags:\n";

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    out.push_back(item);
  }
  return out;
}

}  // namespace

int run_replay_command(std::span<const std::string> args) {
  std::string file;
  bus::BusConfig config;
  config.service = "replay";
  double rate = 1.0;
  std::set<bus::TopicId> topics(bus::kAllTopics.begin(), bus::kAllTopics.end());
  std::uint32_t wait_readers = 0;
  services::Recording recording;
  try {
    if (!args.empty() && !args.front().starts_with("-")) {
      file = args.front();
      args = args.subspan(1);
    }
    const ParsedFlags flags = ParsedFlags::parse(args, kFlags);
    if (flags.has("--help")) {
      std::fputs(kUsageHead, stdout);
      std::fputs(flags_help(kFlags).c_str(), stdout);
      return 0;
    }
    if (file.empty()) {
      throw UsageError("FILE.mcap is required");
    }
    if (const auto v = flags.value("--rate")) {
      rate = parse_number("--rate", *v, core::Bound::non_negative);
    }
    if (const auto v = flags.value("--topics")) {
      try {
        topics = services::parse_topic_list(*v);
      } catch (const std::invalid_argument& e) {
        throw UsageError(std::string("--topics: ") + e.what());
      }
    }
    if (const auto v = flags.value("--dds")) {
      const auto kind = bus::backend_from_name(*v);
      if (!kind) {
        throw UsageError("--dds: expected fastdds, cyclone or inproc, got '" + *v + "'");
      }
      config.backend = *kind;
    } else {
      config.backend = bus::BackendKind::fastdds;
    }
    if (const auto v = flags.value("--domain")) {
      config.domain_id = static_cast<std::uint32_t>(parse_integer("--domain", *v, 0));
    }
    if (const auto v = flags.value("--interfaces")) {
      config.interfaces = split(*v);
    }
    if (const auto v = flags.value("--secure")) {
      // No identity of its own: a replay stands in for the services whose samples it sends, and
      // least privilege gives no identity every topic. The grant is checked when the writers are
      // made (a topic outside it: "cannot create a writer for ...").
      const auto identity = flags.value("--identity");
      if (v->empty() || !identity || identity->empty()) {
        throw UsageError("--secure DIR needs --identity NAME (the identity whose topics are replayed)");
      }
      if (config.backend == bus::BackendKind::inproc) {
        throw UsageError("--secure: the in-process bus has no wire to protect");
      }
      config.security = bus::SecurityConfig{*v, *identity};
    } else if (flags.has("--identity")) {
      throw UsageError("--identity: only with --secure DIR");
    }
    if (const auto v = flags.value("--wait-readers")) {
      wait_readers = static_cast<std::uint32_t>(parse_integer("--wait-readers", *v, 1));
    }
    recording = services::read_recording(file, flags.has("--tolerant") ? mcap::ReadMode::tolerant
                                                                       : mcap::ReadMode::strict);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "qvsim replay: %s\n%s%s", e.what(), kUsageHead, flags_help(kFlags).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim replay: %s: %s\n", file.c_str(), e.what());
    return 2;
  }
  const auto versions = recording.metadata.find("qvsim.versions");
  if (versions != recording.metadata.end() && versions->second.contains("qos_set")) {
    config.qos_set = versions->second.at("qos_set") == "lockstep" ? bus::QosSet::lockstep : bus::QosSet::realtime;
  }

  // SIGINT/SIGTERM stop the replay (watched on a thread; blocked before any other exists).
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::stop_source stop;
  std::jthread watcher([&set, &stop](std::stop_token done) {
    const timespec timeout{0, 100'000'000};
    while (!done.stop_requested()) {
      if (sigtimedwait(&set, nullptr, &timeout) > 0) {
        stop.request_stop();
      }
    }
  });

  try {
    const auto log = services::make_service_logger("replay");
    const bus::Bus bus(config);
    services::Replayer replayer(bus, log, recording, topics);
    if (wait_readers > 0 && !replayer.wait_for_readers(wait_readers, std::chrono::seconds(30))) {
      log->error("fewer than {} matched readers after 30 s", wait_readers);
      return 1;
    }
    const services::ReplaySummary s = replayer.run(rate, stop.get_token());
    std::uint64_t total = 0;
    for (const auto& [topic, n] : s.published) {
      log->info("{}: {} samples", topic, n);
      total += n;
    }
    log->info("replayed {} samples in {:.2f} s (rate {}), {} refused, {} undecodable, worst lag {:.1f} ms", total,
              s.wall_time_s, rate, s.refused, s.undecodable, 1e3 * s.max_lag_s);
    // Let reliable writers deliver what they still hold before the participant goes.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    return s.stopped || s.refused > 0 ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim replay: %s\n", e.what());
    return 1;
  }
}

}  // namespace qvsim::cli
