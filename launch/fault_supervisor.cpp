#include "launch/fault_supervisor.hpp"

#include "common/run_events.hpp"
#include "messages/topology.hpp"

#include <signal.h>

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace qvsim::launch {
namespace {

using Clock = std::chrono::steady_clock;

/// The slot of `service`, or null.
ServiceSlot* slot_of(std::vector<ServiceSlot>* slots, const std::string& service) {
  if (!slots) {
    return nullptr;
  }
  const auto it = std::find_if(slots->begin(), slots->end(), [&](const ServiceSlot& s) { return s.name == service; });
  return it == slots->end() ? nullptr : &*it;
}

}  // namespace

class FaultSupervisor::Observations final : public ObservedRun {
 public:
  explicit Observations(const RunMonitor& monitor) : monitor_(monitor) {}
  std::deque<Clock::time_point> truth_arrivals() const override { return monitor_.truth_arrivals(); }
  std::deque<Clock::time_point> estimate_arrivals() const override { return monitor_.estimate_arrivals(); }
  std::deque<Clock::time_point> status_arrivals(const std::string& source) const override {
    return monitor_.status_arrivals(source);
  }
  std::vector<MonitorEvent> service_events() const override { return monitor_.service_events(); }
  std::vector<std::pair<double, double>> attitude_errors() const override { return monitor_.attitude_errors(); }
  std::vector<std::pair<double, double>> attitude_sigmas() const override { return monitor_.attitude_sigmas(); }
  bus::ReaderStats status_stats() const override { return monitor_.status_stats(); }

 private:
  const RunMonitor& monitor_;
};

/// The injector's actions: signals to the slots' processes, the bus, nftables. `slots` is null
/// outside a poll (heal_all: network faults only).
class FaultSupervisor::Sink final : public FaultSink {
 public:
  Sink(FaultSupervisor& supervisor, std::vector<ServiceSlot>* slots) : s_(supervisor), slots_(slots) {}

  Clock::time_point now() override { return Clock::now(); }
  MonitorProgress progress() override { return s_.monitor_.progress(); }
  bool running(const std::string& service) override {
    ServiceSlot* slot = slot_of(slots_, service);
    return !(slot == nullptr || !slot->runner || slot->runner->poll() || s_.pending(*slot));
  }
  void injected(std::size_t index, const FaultRecord& record) override {
    s_.metrics_.start(index, record, *s_.observed_);
  }
  Clock::time_point kill(const std::string& service, std::size_t index, std::optional<double> restart_after_s) override {
    signal(service, SIGKILL);  // the supervision loop sees the exit only at its next poll
    const Clock::time_point at = Clock::now();
    s_.policy_.expect_kill(service, index, restart_after_s, at);
    return at;
  }
  void pause(const std::string& service) override { signal(service, SIGSTOP); }
  void resume(const std::string& service) override { signal(service, SIGCONT); }
  bool listeners_matched() override { return s_.fault_out_.stats().matched_readers >= 4; }
  bool send(const messages::FaultCommand& command) override { return s_.fault_out_.write(command); }
  void add_loss(std::uint64_t id, const std::string& host, const std::string& peer_host, double p) override {
    net().add_loss(id, host, peer_host, p);
  }
  void add_partition(std::uint64_t id, const std::string& host) override { net().add_partition(id, host); }
  void remove(std::uint64_t id) override { net().remove(id); }
  std::int64_t dropped_packets(std::uint64_t id) override { return net().dropped_packets(id); }
  void publish(messages::EventKind kind, messages::EventCode code, const std::string& text,
               Clock::time_point at) override {
    s_.publish(kind, code, text, at);
  }
  void log(const std::string& text) override { process::print_line("[qvsim run] " + text); }
  void release_hold(std::uint64_t tick) override {
    messages::Event release;
    release.header.tick = tick;
    release.header.sim_time_s = static_cast<double>(tick) * s_.tick_s_;
    release.kind = messages::EventKind::info;
    release.severity = messages::Severity::info;
    release.code = static_cast<std::uint32_t>(messages::EventCode::fault_release);
    release.text = "fault hold at tick " + std::to_string(tick) + " released";
    s_.event_out_.write(release);
  }

 private:
  void signal(const std::string& service, int sig) {
    if (ServiceSlot* slot = slot_of(slots_, service); slot && slot->runner) {
      slot->runner->signal(sig);
    }
  }
  NetFaults& net() {
    if (!s_.net_) {
      throw std::logic_error("network fault without a deployment");  // the injector skips those
    }
    return *s_.net_;
  }

  FaultSupervisor& s_;
  std::vector<ServiceSlot>* slots_;
};

FaultSupervisor::FaultSupervisor(const core::SimScenario& scenario, const bus::Bus& bus, const RunMonitor& monitor,
                                 const Deployment* deployment)
    : tick_s_(scenario.dynamics.tick_s),
      monitor_(monitor),
      observed_(std::make_unique<Observations>(monitor)),
      policy_(scenario.supervision),
      injector_(scenario, deployment),
      event_out_(bus.writer<messages::Event>()),
      fault_out_(bus.writer<messages::FaultCommand>()),
      fault_in_(bus.reader<messages::FaultCommand>({[this](const messages::FaultCommand& c) {
                                                      if (c.header.source == "launcher" || messages::is_topic_fault(c.kind)) {
                                                        return;  // our own, or the services' to apply
                                                      }
                                                      const std::lock_guard lock(inbox_mutex_);
                                                      inbox_.push_back(c);
                                                    },
                                                    nullptr})),
      hold_in_(bus.reader<messages::Event>({[this](const messages::Event& e) {
                                              if (e.header.source == messages::service_name(messages::ServiceId::dynamics) &&
                                                  e.code == static_cast<std::uint32_t>(messages::EventCode::fault_hold)) {
                                                const std::lock_guard lock(inbox_mutex_);
                                                holds_.insert(e.header.tick);
                                              }
                                            },
                                            nullptr})) {
  if (deployment) {
    net_.emplace(*deployment);
  }
}

FaultSupervisor::~FaultSupervisor() = default;

void FaultSupervisor::publish(messages::EventKind kind, messages::EventCode code, const std::string& text,
                              Clock::time_point at) {
  process::print_line("[qvsim run] " + text);
  const MonitorProgress p = monitor_.progress();
  messages::Event e;
  e.header.tick = p.last_tick.value_or(0);
  e.header.sim_time_s = p.sim_time_s;
  e.kind = kind;
  e.severity = kind == messages::EventKind::error ? messages::Severity::error
               : kind == messages::EventKind::fault ? messages::Severity::warning
                                                     : messages::Severity::info;
  e.code = static_cast<std::uint32_t>(code);
  e.text = text.substr(0, messages::kMaxEventTextChars);
  // The wall clock of `at`: the two clocks read back to back, so the stamp is the instant the
  // launcher measured, however late this publish runs (a loaded machine: tens of ms).
  const auto stamp = std::chrono::system_clock::now() -
                     std::chrono::duration_cast<std::chrono::system_clock::duration>(Clock::now() - at);
  event_out_.write(e, stamp);
}

bool FaultSupervisor::pending(const ServiceSlot& slot) const {
  return policy_.pending(slot.name) || injector_.paused(slot.name);
}

bool FaultSupervisor::on_exit(ServiceSlot& slot, int code, bool run_over) {
  slot.last_exit_code = code;
  const RestartDecision d = policy_.on_exit(slot.name, slot.restarts, code, run_over, Clock::now());
  switch (d.action) {
    case RestartDecision::Action::exit:
      break;
    case RestartDecision::Action::give_up:
      publish(messages::EventKind::error, messages::EventCode::gave_up,
              fmt::format("{} exited with code {}; {} restarts used, not restarting", slot.name, code, slot.restarts),
              Clock::now());
      break;
    case RestartDecision::Action::restart:
      if (!d.fault) {  // a fault's kill was announced at its injection
        publish(messages::EventKind::fault, messages::EventCode::detected,
                fmt::format("{} exited with code {}; restart {} in {:.2f} s", slot.name, code, slot.restarts + 1,
                            d.delay_s),
                Clock::now());
      }
      break;
    case RestartDecision::Action::stay_down:
      injector_.service_lost(*d.fault);  // the run goes on without it (real time) or stops at a lockstep bound
      break;
    case RestartDecision::Action::run_over:
      break;
  }
  return d.handled();
}

void FaultSupervisor::restart(ServiceSlot& slot, std::optional<std::size_t> fault) {
  slot.runner.reset();  // reaped already; joins its log pump
  const RestartArgs args =
      RestartPolicy::restart_args(slot.name, fault ? injector_.faults().at(*fault).hold_tick : std::nullopt);
  slot.runner = slot.spawn(args.resume, args.rejoin_tick);
  ++slot.restarts;
  const Clock::time_point back = Clock::now();
  if (fault) {
    injector_.service_back(*fault, back, monitor_.progress().sim_time_s);
  }
  publish(messages::EventKind::resumed, messages::EventCode::restarted,
          fmt::format("{} restarted (restart {}{})", slot.name, slot.restarts,
                      args.resume ? ", resuming from its checkpoint" : ""),
          back);
}

void FaultSupervisor::step(std::vector<ServiceSlot>& slots, bool run_over) {
  const Clock::time_point now = Clock::now();
  const double sim_s = monitor_.progress().sim_time_s;
  std::vector<messages::FaultCommand> commands;
  std::set<std::uint64_t> holds;
  if (!run_over) {
    const std::lock_guard lock(inbox_mutex_);
    commands.swap(inbox_);
    holds.swap(holds_);
  }
  Sink sink(*this, &slots);
  injector_.step(now, sim_s, run_over, commands, holds, sink);
  for (const DueRestart& r : policy_.take_due(now, run_over)) {
    if (ServiceSlot* slot = slot_of(&slots, r.service)) {
      restart(*slot, r.fault);
    }
  }
  const Clock::time_point polled = Clock::now();
  for (const FaultNews& n : metrics_.track(injector_.faults(), polled, *observed_)) {
    publish(n.kind, n.code, n.text, polled);
  }
}

void FaultSupervisor::heal_all() {
  Sink sink(*this, nullptr);
  injector_.heal_all(sink);
  if (net_) {
    net_->remove_all();
  }
}

core::Json FaultSupervisor::to_json(const ServiceReports& reports) const {
  return metrics_.to_json(injector_.faults(), *observed_, reports);
}

}  // namespace qvsim::launch
