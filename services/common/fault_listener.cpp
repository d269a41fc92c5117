#include "common/fault_listener.hpp"

#include "bus/stats_json.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "common/run_events.hpp"
#include "messages/topology.hpp"

namespace qvsim::services {
namespace {

using bus::TopicId;
using messages::FaultKind;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (const char c : text) {
    h = (h ^ static_cast<unsigned char>(c)) * 0x100000001B3ULL;
  }
  return h;
}

std::string describe(const bus::TopicFault& f) {
  if (f.kind == FaultKind::delay) {
    return fmt::format("delay {} s", f.magnitude);
  }
  return fmt::format("{} p = {}", messages::fault_kind_name(f.kind), f.magnitude);
}

std::string window(const bus::TopicFault& f) {
  const std::string from = f.start_tick == 0 ? std::string("now") : fmt::format("tick {}", f.start_tick);
  return f.duration_ticks == 0 ? "from " + from + " until cleared"
                               : fmt::format("from {} for {} ticks", from, f.duration_ticks);
}

}  // namespace

std::vector<bus::TopicId> published_topics(std::string_view service) {
  const std::optional<messages::ServiceId> id = messages::service_from_name(service);
  if (!id) {
    return {};
  }
  const std::span<const bus::TopicId> topics = messages::published_topics(*id);
  return {topics.begin(), topics.end()};
}

std::uint64_t fault_seed(std::uint64_t scenario_seed, std::string_view service, std::string_view topic) {
  return splitmix64(scenario_seed ^ fnv1a(std::string(service) + "|" + std::string(topic)));
}

FaultListener::FaultListener(const core::SimScenario& scenario, const bus::Bus& bus,
                             std::shared_ptr<spdlog::logger> log)
    : seed_(scenario.seed),
      tick_s_(scenario.dynamics.tick_s),
      service_(bus.config().service),
      topics_(published_topics(service_)),
      shim_(bus.faults()),
      log_(std::move(log)),
      event_out_(bus.writer<messages::Event>(service_ + "/faults")),
      fault_in_(bus.reader<messages::FaultCommand>(
          {.on_sample =
               [this](const messages::FaultCommand& c) {
                 const std::lock_guard lock(mutex_);
                 inbox_.push_back(c);
               },
           .on_reject = [l = log_](const messages::Verdict& v) {
             l->warn("rejected a sample of qvsim/fault: {} ({})", messages::reason_name(v.reason), v.field);
           }})),
      worker_([this](std::stop_token stop) {
        while (!stop.stop_requested()) {
          std::vector<messages::FaultCommand> commands;
          {
            const std::lock_guard lock(mutex_);
            commands.swap(inbox_);
          }
          for (const messages::FaultCommand& c : commands) {
            apply(c);
          }
          announce();
          std::this_thread::sleep_for(kPoll);
        }
      }) {}

FaultListener::~FaultListener() {
  worker_.request_stop();
  worker_.join();
  announce();  // what ended with the last samples
}

void FaultListener::publish(messages::EventCode code, messages::Severity severity, const std::string& text,
                            std::uint64_t tick) {
  log_->log(severity == messages::Severity::info ? spdlog::level::info : spdlog::level::warn, "{}", text);
  messages::Event e = make_event(messages::EventKind::info, severity, EventCode::none,
                                 text.substr(0, messages::kMaxEventTextChars), tick,
                                 static_cast<double>(tick) * tick_s_);
  e.code = static_cast<std::uint32_t>(code);
  event_out_.write(e);
}

void FaultListener::apply(const messages::FaultCommand& c) {
  if (c.target != service_ && c.target != "*") {
    return;
  }
  const auto topic = bus::topic_from_name(c.topic);
  const bool here = topic && std::find(topics_.begin(), topics_.end(), *topic) != topics_.end();
  if (c.kind == FaultKind::clear) {
    for (const TopicId t : topics_) {
      const bool cleared = (c.topic.empty() || topic == t) &&
                           shim_.clear(t, c.fault_id == 0 ? std::nullopt : std::optional<std::uint64_t>(c.fault_id));
      applied_ += cleared ? 1 : 0;
    }
    return;
  }
  if (!messages::is_topic_fault(c.kind)) {
    return;  // the launcher's
  }
  if (!here) {
    if (c.target == service_) {
      ++refused_;
      publish(messages::EventCode::shim_refused, messages::Severity::warning,
              fmt::format("fault {} refused: {} does not publish '{}'", c.fault_id, service_, c.topic), 0);
    }
    return;
  }
  bus::TopicFault f;
  f.kind = c.kind;
  f.magnitude = c.kind == FaultKind::delay ? c.delay_s : c.probability;  // the shim's one number
  f.start_tick = c.start_tick;
  f.duration_ticks = c.duration_ticks;
  f.fault_id = c.fault_id;
  f.seed = fault_seed(seed_, service_, c.topic);
  shim_.set(*topic, f);
  ++applied_;
  {
    const std::lock_guard lock(mutex_);
    if (std::find(fault_ids_.begin(), fault_ids_.end(), c.fault_id) == fault_ids_.end()) {
      fault_ids_.push_back(c.fault_id);
    }
  }
  publish(messages::EventCode::shim_armed, messages::Severity::warning,
          fmt::format("fault {} armed: {} on {} {}", c.fault_id, describe(f), c.topic, window(f)), c.start_tick);
}

void FaultListener::announce() {
  for (const bus::FaultTransition& t : shim_.take_transitions()) {
    const std::string name(bus::topic_name(t.topic));
    if (t.what == bus::FaultTransition::What::activated) {
      publish(messages::EventCode::shim_active, messages::Severity::warning,
              fmt::format("fault {} active: {} on {} from tick {}", t.fault.fault_id, describe(t.fault), name, t.tick),
              t.tick);
    } else {
      const bus::TopicFaultStats s = shim_.stats(t.topic);
      publish(messages::EventCode::shim_ended, messages::Severity::info,
              fmt::format("fault {} {}: {} on {} at tick {} (so far on this topic: {} dropped, {} delayed, {} "
                          "duplicated, {} reordered)",
                          t.fault.fault_id, t.what == bus::FaultTransition::What::expired ? "expired" : "cleared",
                          describe(t.fault), name, t.tick, s.dropped, s.delayed, s.duplicated, s.reordered),
              t.tick);
    }
  }
}

FaultShimSummary FaultListener::summary() const {
  FaultShimSummary out;
  out.fault_in = fault_in_.stats();
  out.applied = applied_.load();
  out.refused = refused_.load();
  out.events_out = event_out_.stats();
  for (const TopicId t : topics_) {
    const bus::TopicFaultStats s = shim_.stats(t);
    if (s.routed > 0) {
      out.topics[std::string(bus::topic_name(t))] = s;
    }
  }
  const std::lock_guard lock(mutex_);
  for (const std::uint64_t id : fault_ids_) {
    out.faults[std::to_string(id)] = shim_.fault_stats(id);
  }
  return out;
}

}  // namespace qvsim::services
