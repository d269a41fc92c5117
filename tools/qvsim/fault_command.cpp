#include "fault_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "bus/bus.hpp"
#include "cli_args.hpp"
#include "launch/run_control.hpp"

namespace qvsim::cli {
namespace {

using messages::FaultKind;
using Clock = std::chrono::steady_clock;

constexpr FlagSpec kFlags[] = {
    {"--run", "DIR", "the running qvsim run's output folder (it holds control.json)"},
    {"--target", "SERVICE", "dynamics | sensors | estimator | controller ('*' for every service; clear only)"},
    {"--topic", "TOPIC", "topic faults: a topic the target publishes (qvsim/measurement/vector, ...)"},
    {"--peer", "SERVICE", "loss: the service at the other end"},
    {"--delay-s", "SECONDS", "delay: wall-clock delay of each sample"},
    {"--probability", "P", "drop, duplicate, reorder: per sample, in [0, 1]"},
    {"--percent", "P", "loss: packet loss in percent"},
    {"--at-s", "SIM_SECONDS", "topic faults: first simulation time hit (default: now)"},
    {"--duration-s", "SECONDS", "topic faults: sim time; pause, loss, partition: wall clock (default: until cleared)"},
    {"--restart-after-s", "SECONDS", "kill: restart after this long (default: the restart policy)"},
    {"--id", "N", "fault id (default: from the clock); clear: the fault to end (default every one)"},
    {"--wait-s", "SECONDS", "print the run's events this long after publishing (default 2)"},
    {"--help", "", "this text"},
};

constexpr const char* kUsageHead =
    "usage: qvsim fault --run DIR KIND [flags]\n"
    "  KIND: delay | drop | duplicate | reorder | kill | pause | loss | partition | clear\n"
    "  e.g. qvsim fault --run out/run-1 delay --target sensors --topic qvsim/measurement/vector --delay-s 0.2 "
    "--duration-s 5\n\nflags:\n";

constexpr std::pair<std::string_view, FaultKind> kKinds[] = {
    {"clear", FaultKind::clear}, {"drop", FaultKind::drop},   {"delay", FaultKind::delay},
    {"duplicate", FaultKind::duplicate}, {"reorder", FaultKind::reorder}, {"kill", FaultKind::kill},
    {"pause", FaultKind::pause}, {"loss", FaultKind::loss},   {"partition", FaultKind::partition}};

std::optional<FaultKind> kind_named(std::string_view name) {
  for (const auto& [n, k] : kKinds) {
    if (n == name) {
      return k;
    }
  }
  return std::nullopt;
}

bool takes_value(std::string_view flag) {
  for (const FlagSpec& f : kFlags) {
    if (f.name == flag) {
      return !f.value_name.empty();
    }
  }
  return false;
}

struct Request final {
  std::string run_dir;
  messages::FaultCommand command;
  std::optional<double> duration_s;
  std::optional<double> at_s;
  double wait_s = 2.0;
};

std::optional<Request> parse(std::span<const std::string> args) {
  // KIND is the one argument that is neither a flag nor a flag's value.
  std::vector<std::string> rest;
  std::optional<std::string> kind_text;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const bool is_value = i > 0 && args[i - 1].starts_with("--") && args[i - 1].find('=') == std::string::npos &&
                          takes_value(args[i - 1]);
    if (!is_value && !args[i].starts_with("-") && !kind_text) {
      kind_text = args[i];
    } else {
      rest.push_back(args[i]);
    }
  }
  const ParsedFlags flags = ParsedFlags::parse(rest, kFlags);
  if (flags.has("--help")) {
    return std::nullopt;
  }
  if (!kind_text) {
    throw UsageError("KIND is required (delay, drop, duplicate, reorder, kill, pause, loss, partition, clear)");
  }
  const std::optional<FaultKind> kind = kind_named(*kind_text);
  if (!kind) {
    throw UsageError("unknown fault kind '" + *kind_text + "'");
  }
  Request r;
  r.run_dir = flags.value("--run").value_or("");
  if (r.run_dir.empty()) {
    throw UsageError("--run DIR is required");
  }
  messages::FaultCommand& c = r.command;
  c.kind = *kind;
  c.target = flags.value("--target").value_or(*kind == FaultKind::clear ? "*" : "");
  if (c.target.empty()) {
    throw UsageError("--target SERVICE is required for " + *kind_text);
  }
  const auto only_for = [&](std::string_view flag, std::initializer_list<FaultKind> kinds) {
    if (flags.has(flag) && std::find(kinds.begin(), kinds.end(), *kind) == kinds.end()) {
      throw UsageError(std::string(flag) + ": not for " + *kind_text);
    }
  };
  only_for("--topic", {FaultKind::drop, FaultKind::delay, FaultKind::duplicate, FaultKind::reorder, FaultKind::clear});
  only_for("--delay-s", {FaultKind::delay});
  only_for("--probability", {FaultKind::drop, FaultKind::duplicate, FaultKind::reorder});
  only_for("--percent", {FaultKind::loss});
  only_for("--peer", {FaultKind::loss});
  only_for("--restart-after-s", {FaultKind::kill});
  only_for("--at-s", {FaultKind::drop, FaultKind::delay, FaultKind::duplicate, FaultKind::reorder});
  c.topic = flags.value("--topic").value_or("");
  if (messages::is_topic_fault(*kind) && c.topic.empty()) {
    throw UsageError("--topic TOPIC is required for " + *kind_text);
  }
  const auto required_number = [&](std::string_view flag, core::Bound bound) {
    const auto v = flags.value(flag);
    if (!v) {
      throw UsageError(std::string(flag) + " is required for " + *kind_text);
    }
    return parse_number(flag, *v, bound);
  };
  switch (*kind) {
    case FaultKind::delay: c.magnitude = required_number("--delay-s", core::Bound::non_negative); break;
    case FaultKind::drop:
    case FaultKind::duplicate:
    case FaultKind::reorder: c.magnitude = required_number("--probability", core::Bound::non_negative); break;
    case FaultKind::loss:
      c.magnitude = required_number("--percent", core::Bound::non_negative) / 100.0;
      c.topic = flags.value("--peer").value_or("");
      if (c.topic.empty()) {
        throw UsageError("--peer SERVICE is required for loss");
      }
      break;
    case FaultKind::kill:
      if (const auto v = flags.value("--restart-after-s")) {
        c.magnitude = parse_number("--restart-after-s", *v, core::Bound::non_negative);
      }
      break;
    default: break;
  }
  if (const auto v = flags.value("--duration-s")) {
    r.duration_s = parse_number("--duration-s", *v, core::Bound::positive);
  }
  if (const auto v = flags.value("--at-s")) {
    r.at_s = parse_number("--at-s", *v, core::Bound::non_negative);
  }
  if (const auto v = flags.value("--wait-s")) {
    r.wait_s = parse_number("--wait-s", *v, core::Bound::non_negative);
  }
  if (const auto v = flags.value("--id")) {
    c.fault_id = static_cast<std::uint64_t>(parse_integer("--id", *v, 0));
  } else if (*kind != FaultKind::clear) {
    c.fault_id = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count() %
        1'000'000'000);
  }
  const messages::Verdict v = messages::validate([&] {
    messages::FaultCommand probe = c;  // the stamps the writer adds
    probe.header.seq = 1;
    probe.header.source = "operator";
    probe.header.wall_time_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
    return probe;
  }());
  if (!v.ok()) {
    throw UsageError(fmt::format("the fault is invalid: {} ({})", messages::reason_name(v.reason), v.field));
  }
  return r;
}

}  // namespace

int run_fault_command(std::span<const std::string> args) {
  Request r;
  try {
    const std::optional<Request> parsed = parse(args);
    if (!parsed) {
      std::fputs(kUsageHead, stdout);
      std::fputs(flags_help(kFlags).c_str(), stdout);
      return 0;
    }
    r = *parsed;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "qvsim fault: %s\n%s%s", e.what(), kUsageHead, flags_help(kFlags).c_str());
    return 2;
  }
  try {
    const launch::RunControl control = launch::read_run_control(r.run_dir);
    if (!control.netns.empty()) {
      launch::enter_netns(control.netns);  // before any thread: the bus's participant lives on the launcher's host
    }
    messages::FaultCommand& c = r.command;
    if (r.duration_s) {
      c.duration_ticks = static_cast<std::uint64_t>(std::llround(*r.duration_s / control.tick_s));
    }
    if (r.at_s) {
      c.start_tick = static_cast<std::uint64_t>(std::llround(*r.at_s / control.tick_s));
    }
    const bus::Bus bus(control_bus_config(control, "operator"));
    std::mutex print_mutex;
    auto events = bus.reader<messages::Event>({[&](const messages::Event& e) {
                                                 const std::lock_guard lock(print_mutex);
                                                 std::fprintf(stdout, "[%s] %s\n", e.header.source.c_str(),
                                                              e.text.c_str());
                                                 std::fflush(stdout);
                                               },
                                               nullptr});
    auto out = bus.writer<messages::FaultCommand>();
    // Discovery: wait until some readers match, then a little longer for the rest to.
    if (!out.wait_for_readers(1, std::chrono::seconds(10))) {
      std::fprintf(stderr, "qvsim fault: no reader of qvsim/fault matched within 10 s (domain %u)\n",
                   control.bus.domain_id);
      return 1;
    }
    std::uint32_t matched = 0;
    const Clock::time_point settle_until = Clock::now() + std::chrono::seconds(3);
    Clock::time_point stable_since = Clock::now();
    while (Clock::now() < settle_until && Clock::now() - stable_since < std::chrono::milliseconds(700)) {
      const std::uint32_t now_matched = out.stats().matched_readers;
      if (now_matched != matched) {
        matched = now_matched;
        stable_since = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // The run may have ended while this process joined its bus: then no one is left to fault.
    if (!launch::run_is_live(control) || out.stats().matched_readers == 0) {
      std::fprintf(stderr, "qvsim fault: the run in %s ended before the fault was published\n", r.run_dir.c_str());
      return 1;
    }
    if (!out.write(c)) {
      std::fprintf(stderr, "qvsim fault: the FaultCommand was not published\n");
      return 1;
    }
    std::fprintf(stdout, "qvsim fault: published %s (fault %llu) for %s to %u readers\n",
                 messages::fault_kind_name(c.kind), static_cast<unsigned long long>(c.fault_id), c.target.c_str(),
                 out.stats().matched_readers);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::duration<double>(r.wait_s));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim fault: %s\n", e.what());
    return 1;
  }
}

}  // namespace qvsim::cli
