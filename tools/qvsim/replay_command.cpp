#include "replay_command.hpp"

#include <pthread.h>
#include <signal.h>

#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <stop_token>
#include <thread>

#include "bus/bus.hpp"
#include "cli/cli_args.hpp"
#include "common/service_main.hpp"
#include "mcap/split_parts.hpp"
#include "recorder/replayer.hpp"

namespace qvsim::cli {
namespace {

constexpr const char* kFooter = "Exit codes: 0 done, 1 stopped or a sample was refused, 2 bad input (flags, damaged file).";

struct Flags final {
  std::optional<std::string> file;
  std::optional<double> rate;
  std::optional<std::string> topics;
  std::optional<std::string> dds;
  std::optional<long> domain;
  std::optional<std::string> interfaces;
  std::optional<long> wait_readers;
  bool tolerant = false;
  std::optional<std::string> secure;
  std::optional<std::string> identity;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream items(text);
  for (std::string item; std::getline(items, item, ',');) {
    out.push_back(item);
  }
  return out;
}

/// The bus the replay publishes on, from the flags.
bus::BusConfig bus_config(const Flags& flags) {
  bus::BusConfig config;
  config.service = "replay";
  if (flags.dds) {
    const auto kind = bus::backend_from_name(*flags.dds);
    if (!kind) {
      throw UsageError("--dds", "expected fastdds, cyclone or inproc, got '" + *flags.dds + "'");
    }
    config.backend = *kind;
  } else {
    config.backend = bus::BackendKind::fastdds;
  }
  config.domain_id = static_cast<std::uint32_t>(flags.domain.value_or(0));
  if (flags.interfaces) {
    config.interfaces = split(*flags.interfaces);
  }
  if (flags.secure) {
    // No identity of its own: a replay stands in for the services whose samples it sends, and
    // least privilege gives no identity every topic. The grant is checked when the writers are
    // made (a topic outside it: "cannot create a writer for ...").
    if (flags.secure->empty() || !flags.identity || flags.identity->empty()) {
      throw UsageError("--secure DIR needs --identity NAME (the identity whose topics are replayed)");
    }
    if (config.backend == bus::BackendKind::inproc) {
      throw UsageError("--secure", "the in-process bus has no wire to protect");
    }
    config.security = bus::SecurityConfig{*flags.secure, *flags.identity};
  } else if (flags.identity) {
    throw UsageError("--identity", "only with --secure DIR");
  }
  return config;
}

int run(const Flags& flags) {
  const std::string& file = *flags.file;
  const double rate = flags.rate.value_or(1.0);
  std::set<bus::TopicId> topics(bus::kAllTopics.begin(), bus::kAllTopics.end());
  if (flags.topics) {
    try {
      topics = services::parse_topic_list(*flags.topics);
    } catch (const std::invalid_argument& e) {
      throw UsageError("--topics", e.what());
    }
  }
  bus::BusConfig config = bus_config(flags);
  const auto wait_readers = static_cast<std::uint32_t>(flags.wait_readers.value_or(0));
  services::Recording recording;
  try {
    // A split recording (FILE, FILE's stem + _001, ...) is replayed part after part as one.
    const std::vector<std::filesystem::path> parts = mcap::recording_parts(file);
    if (parts.size() > 1) {
      std::fprintf(stderr, "qvsim replay: %s and %zu split parts after it\n", file.c_str(), parts.size() - 1);
    }
    recording = services::read_recording(parts, flags.tolerant ? mcap::ReadMode::tolerant : mcap::ReadMode::strict);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim replay: %s: %s\n", file.c_str(), e.what());
    return kExitBadInput;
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
      return kExitFailed;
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
    return s.stopped || s.refused > 0 ? kExitFailed : kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim replay: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Verb add_replay_command(Command qvsim) {
  Command app = add_command(qvsim, "replay", "republish a recording's samples on the bus");
  app.footer(kFooter);
  const auto flags = std::make_shared<Flags>();
  add_text(app, "FILE.mcap", flags->file, "", "the recording (with its split parts FILE_001.mcap, ... if any)")
      .required();
  add_number(app, "--rate", flags->rate, core::Bound::non_negative, "X",
             "speed relative to the recording (default 1; 0 = as fast as possible)");
  add_text(app, "--topics", flags->topics, "LIST",
           "comma-separated topics (default: all; 'measurements' = both measurement topics)");
  add_text(app, "--dds", flags->dds, "fastdds|cyclone|inproc", "backend (default fastdds)");
  add_integer(app, "--domain", flags->domain, 0, std::numeric_limits<std::uint32_t>::max(), "N",
              "DDS domain id (default 0)");
  add_text(app, "--interfaces", flags->interfaces, "ADDR,...", "addresses to bind (default 127.0.0.1)");
  add_integer(app, "--wait-readers", flags->wait_readers, 1, std::numeric_limits<std::uint32_t>::max(), "N",
              "first wait up to 30 s until each topic has N matched readers");
  add_switch(app, "--tolerant", flags->tolerant, "replay the readable prefix of a cut file (default: refuse it)");
  add_text(app, "--secure", flags->secure, "DIR",
           "DDS Security with the keystore DIR (qvsim keystore init); needs --identity");
  add_text(app, "--identity", flags->identity, "NAME",
           "the keystore identity to publish as: its grant must cover the topics (e.g. sensors with --topics "
           "measurements)");
  return {app, [flags] { return run(*flags); }};
}

}  // namespace qvsim::cli
