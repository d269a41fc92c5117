#include "fault_command.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "bus/bus.hpp"
#include "cli/cli_args.hpp"
#include "core/tick_grid.hpp"
#include "launch/run_control.hpp"

namespace qvsim::cli {
namespace {

using messages::FaultKind;

constexpr const char* kFooter =
    "e.g. qvsim fault --run out/run-1 delay --target sensors --topic qvsim/measurement/vector --delay-s 0.2 "
    "--duration-s 5\n"
    "Exit codes: 0 published once every reader of the run's qvsim/fault had matched (the launcher's, each\n"
    "service's, the recorder's), 1 no run to join, or not all of them matched within 10 s, 2 bad input.";

// The kinds an operator may name: the injectable ones and clear, named as messages names them.
constexpr auto kKinds = [] {
  std::array<FaultKind, messages::kInjectableFaultKinds.size() + 1> out{};
  std::copy(messages::kInjectableFaultKinds.begin(), messages::kInjectableFaultKinds.end(), out.begin());
  out.back() = FaultKind::clear;
  return out;
}();

std::optional<FaultKind> kind_named(std::string_view name) {
  for (const FaultKind k : kKinds) {
    if (name == messages::fault_kind_name(k)) {
      return k;
    }
  }
  return std::nullopt;
}

std::string kind_choices() {
  std::vector<std::string_view> names;
  for (const FaultKind k : kKinds) {
    names.emplace_back(messages::fault_kind_name(k));
  }
  return fmt::format("{}", fmt::join(names, " | "));
}

struct Flags final {
  std::optional<std::string> kind;
  std::optional<std::string> run;
  std::optional<std::string> target;
  std::optional<std::string> topic;
  std::optional<std::string> peer;
  std::optional<double> delay_s;
  std::optional<double> probability;
  std::optional<double> percent;
  std::optional<double> at_s;
  std::optional<double> duration_s;
  std::optional<double> restart_after_s;
  std::optional<long> id;
  std::optional<double> wait_s;
};

struct Request final {
  std::string run_dir;
  messages::FaultCommand command;
  std::optional<double> duration_s;
  std::optional<double> at_s;
  double wait_s = 2.0;
};

Request request_of(const Flags& flags) {
  const std::string& kind_text = *flags.kind;
  const std::optional<FaultKind> kind = kind_named(kind_text);
  if (!kind) {
    throw UsageError("KIND", "unknown fault kind '" + kind_text + "'");
  }
  Request r;
  r.run_dir = *flags.run;
  if (r.run_dir.empty()) {
    throw UsageError("--run", "required");
  }
  messages::FaultCommand& c = r.command;
  c.kind = *kind;
  c.target = flags.target.value_or(*kind == FaultKind::clear ? "*" : "");
  if (c.target.empty()) {
    throw UsageError("--target", "required for " + kind_text);
  }
  const auto only_for = [&](const char* flag, bool given, std::initializer_list<FaultKind> kinds) {
    if (given && std::find(kinds.begin(), kinds.end(), *kind) == kinds.end()) {
      throw UsageError(flag, "not for " + kind_text);
    }
  };
  only_for("--topic", flags.topic.has_value(),
           {FaultKind::drop, FaultKind::delay, FaultKind::duplicate, FaultKind::reorder, FaultKind::clear});
  only_for("--delay-s", flags.delay_s.has_value(), {FaultKind::delay});
  only_for("--probability", flags.probability.has_value(), {FaultKind::drop, FaultKind::duplicate, FaultKind::reorder});
  only_for("--percent", flags.percent.has_value(), {FaultKind::loss});
  only_for("--peer", flags.peer.has_value(), {FaultKind::loss});
  only_for("--restart-after-s", flags.restart_after_s.has_value(), {FaultKind::kill});
  only_for("--at-s", flags.at_s.has_value(), {FaultKind::drop, FaultKind::delay, FaultKind::duplicate, FaultKind::reorder});
  c.topic = flags.topic.value_or("");
  if (messages::is_topic_fault(*kind) && c.topic.empty()) {
    throw UsageError("--topic", "required for " + kind_text);
  }
  const auto required = [&](const char* flag, const std::optional<double>& value) {
    if (!value) {
      throw UsageError(flag, "required for " + kind_text);
    }
    return *value;
  };
  switch (*kind) {
    case FaultKind::delay: c.delay_s = required("--delay-s", flags.delay_s); break;
    case FaultKind::drop:
    case FaultKind::duplicate:
    case FaultKind::reorder: c.probability = required("--probability", flags.probability); break;
    case FaultKind::loss:
      c.probability = required("--percent", flags.percent) / 100.0;
      c.peer = flags.peer.value_or("");
      if (c.peer.empty()) {
        throw UsageError("--peer", "required for loss");
      }
      break;
    case FaultKind::kill: c.restart_after_s = flags.restart_after_s.value_or(0.0); break;
    default: break;
  }
  r.duration_s = flags.duration_s;
  r.at_s = flags.at_s;
  r.wait_s = flags.wait_s.value_or(r.wait_s);
  if (flags.id) {
    c.fault_id = static_cast<std::uint64_t>(*flags.id);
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
    throw UsageError(
        fmt::format("the fault is invalid: {} ({})", messages::reason_name(v.reason), v.field));
  }
  return r;
}

/// The flags' seconds as whole ticks of the run (core/tick_grid.hpp). A topic fault acts on a
/// set of ticks, so its --at-s and --duration-s must each lie on the tick grid (grid_ticks; the
/// scenario loader asks the same of a scenario's topic faults); the wall-clock duration of pause,
/// loss and partition travels as the nearest whole ticks (ticks_per). A duration under one tick
/// is refused: 0 ticks would mean "until cleared".
void set_ticks(Request& r, double tick_s) {
  messages::FaultCommand& c = r.command;
  const auto on_grid = [tick_s](const char* flag, double t_s) {
    const std::optional<std::uint64_t> n = core::grid_ticks(t_s, tick_s);
    if (!n) {
      throw UsageError(flag, fmt::format("{:g} s is not on the run's tick grid (dynamics.tick_s = {:g} s): a topic "
                                         "fault starts and ends on whole ticks",
                                         t_s, tick_s));
    }
    return *n;
  };
  if (r.duration_s) {
    c.duration_ticks =
        messages::is_topic_fault(c.kind) ? on_grid("--duration-s", *r.duration_s) : core::ticks_per(*r.duration_s, tick_s);
    if (c.duration_ticks == 0) {
      throw UsageError("--duration-s", fmt::format("{:g} s is under one tick of the run (dynamics.tick_s = {:g} s)",
                                                   *r.duration_s, tick_s));
    }
  }
  if (r.at_s) {
    c.start_tick = on_grid("--at-s", *r.at_s);
  }
}

int run(const Flags& flags) {
  Request r = request_of(flags);
  try {
    const launch::RunControl control = launch::read_run_control(r.run_dir);
    if (!control.netns.empty()) {
      launch::enter_netns(control.netns);  // before any thread: the bus's participant lives on the launcher's host
    }
    messages::FaultCommand& c = r.command;
    set_ticks(r, control.tick_s);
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
    // Discovery: every reader the run has (control.json), so that the fault reaches the service it
    // is for, not only the participants that happened to be discovered first.
    if (!out.wait_for_readers(control.fault_readers, std::chrono::seconds(10))) {
      std::fprintf(stderr,
                   "qvsim fault: %u of the run's %u readers of qvsim/fault matched within 10 s (domain %u; a service "
                   "restarting?): not published\n",
                   out.stats().matched_readers, control.fault_readers, control.bus.domain_id);
      return kExitFailed;
    }
    // The run may have ended while this process joined its bus: then no one is left to fault.
    if (!launch::run_is_live(control) || out.stats().matched_readers == 0) {
      std::fprintf(stderr, "qvsim fault: the run in %s ended before the fault was published\n", r.run_dir.c_str());
      return kExitFailed;
    }
    if (!out.write(c)) {
      std::fprintf(stderr, "qvsim fault: the FaultCommand was not published\n");
      return kExitFailed;
    }
    std::fprintf(stdout, "qvsim fault: published %s (fault %llu) for %s to %u readers\n",
                 messages::fault_kind_name(c.kind), static_cast<unsigned long long>(c.fault_id), c.target.c_str(),
                 out.stats().matched_readers);
    std::fflush(stdout);
    std::this_thread::sleep_for(std::chrono::duration<double>(r.wait_s));
    return kExitOk;
  } catch (const UsageError&) {
    throw;  // bad input (set_ticks), not a failed run
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim fault: %s\n", e.what());
    return kExitFailed;
  }
}

}  // namespace

Verb add_fault_command(Command qvsim) {
  Command app = add_command(qvsim, "fault", "inject a fault into a running qvsim run: fault --run DIR KIND ...");
  app.footer(kFooter);
  const auto flags = std::make_shared<Flags>();
  add_text(app, "KIND", flags->kind, "", kind_choices())
      .required();
  add_text(app, "--run", flags->run, "DIR", "the running qvsim run's output folder (it holds control.json)").required();
  add_text(app, "--target", flags->target, "SERVICE",
           "dynamics | sensors | estimator | controller ('*' for every service; clear only)");
  add_text(app, "--topic", flags->topic, "TOPIC",
           "topic faults: a topic the target publishes (qvsim/measurement/vector, ...)");
  add_text(app, "--peer", flags->peer, "SERVICE", "loss: the service at the other end");
  const auto non_negative = core::Bound::non_negative;
  add_number(app, "--delay-s", flags->delay_s, non_negative, "SECONDS", "delay: wall-clock delay of each sample");
  add_number(app, "--probability", flags->probability, non_negative, "P",
             "drop, duplicate, reorder: per sample, in [0, 1]");
  add_number(app, "--percent", flags->percent, non_negative, "P", "loss: packet loss in percent");
  add_number(app, "--at-s", flags->at_s, non_negative, "SIM_SECONDS",
             "topic faults: first simulation time hit (default: now)");
  add_number(app, "--duration-s", flags->duration_s, core::Bound::positive, "SECONDS",
             "topic faults: sim time; pause, loss, partition: wall clock (default: until cleared)");
  add_number(app, "--restart-after-s", flags->restart_after_s, non_negative, "SECONDS",
             "kill: restart after this long (default: the restart policy)");
  add_integer(app, "--id", flags->id, 0, std::numeric_limits<long>::max(), "N",
              "fault id (default: from the clock); clear: the fault to end (default every one)");
  add_number(app, "--wait-s", flags->wait_s, non_negative, "SECONDS",
             "print the run's events this long after publishing (default 2)");
  return {app, [flags] { return run(*flags); }};
}

}  // namespace qvsim::cli
