#pragma once
// FaultListener: a service's end of qvsim/fault (docs/services.md, "Faults"). It subscribes to
// FaultCommand, takes the topic faults (drop, delay, duplicate, reorder) and clears addressed to
// its service (target = the service's name or "*") on a topic the service publishes, and sets
// them in the bus's FaultShim (bus/fault_shim.hpp), which the service's writers consult. Other
// kinds (kill, pause, loss, partition) are the launcher's and are left alone. Invalid commands
// are rejected and counted by the bus like every other sample (fault_in.rejected_total).
//
// Each fault's random stream is seeded from the scenario's seed, the service and the topic
// (splitmix64 over seed ⊕ FNV-1a("service|topic")), so a scenario hits the same samples in every
// run that writes the same samples.
//
// It announces, as an Event on qvsim/event (source "<service>/faults", kind info so that the
// launcher's fault detection does not take it for a symptom; codes messages::EventCode::shim_*): a fault
// set (armed), its first affected sample (active), its end (cleared or expired, with what the
// shim did), and a command it refused (a topic the service does not publish). Commands arrive
// on the vendor's thread; a small thread applies them and publishes, every kPoll.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/logger.h>

#include "bus/bus.hpp"
#include "bus/stats_json.hpp"
#include "core/json_fields.hpp"
#include "core/sim_scenario.hpp"
#include "messages/event_codes.hpp"

namespace qvsim::services {

/// The topics a service publishes (messages/topology.hpp; empty for a name that is none of the four).
std::vector<bus::TopicId> published_topics(std::string_view service);

/// The seed of the shim's random stream for (scenario seed, service, topic).
std::uint64_t fault_seed(std::uint64_t scenario_seed, std::string_view service, std::string_view topic);

/// What a service's fault listener did, in its summary ("fault_shim").
struct FaultShimSummary final {
  bus::ReaderStats fault_in;
  std::uint64_t applied = 0;  ///< commands addressed to this service and applied
  std::uint64_t refused = 0;  ///< addressed to it, but not applicable here
  bus::WriterStats events_out;
  std::map<std::string, bus::TopicFaultStats> topics;  ///< by topic name, topics a fault touched
  std::map<std::string, bus::TopicFaultStats> faults;  ///< by fault id (decimal)
};

template <core::FieldsOf<FaultShimSummary> S, class Visit>
void fields(S& s, Visit& v) {
  v("fault_in", s.fault_in);
  v("applied", s.applied);
  v("refused", s.refused);
  v("events_out", s.events_out);
  v("topics", s.topics);
  v("faults", s.faults);
}

class FaultListener final {
 public:
  static constexpr std::chrono::milliseconds kPoll{20};

  FaultListener(const core::SimScenario& scenario, const bus::Bus& bus, std::shared_ptr<spdlog::logger> log);
  ~FaultListener();
  FaultListener(const FaultListener&) = delete;
  FaultListener& operator=(const FaultListener&) = delete;

  FaultShimSummary summary() const;

 private:
  void apply(const messages::FaultCommand& c);
  void announce();
  void publish(messages::EventCode code, messages::Severity severity, const std::string& text, std::uint64_t tick);

  std::uint64_t seed_;
  double tick_s_;
  std::string service_;
  std::vector<bus::TopicId> topics_;
  bus::FaultShim& shim_;
  std::shared_ptr<spdlog::logger> log_;
  mutable std::mutex mutex_;
  std::vector<messages::FaultCommand> inbox_;
  std::vector<std::uint64_t> fault_ids_;  // the topic faults applied, for the summary
  std::atomic<std::uint64_t> applied_{0};
  std::atomic<std::uint64_t> refused_{0};
  bus::Writer<messages::Event> event_out_;
  bus::Reader<messages::FaultCommand> fault_in_;
  std::jthread worker_;  // last: stops first
};

}  // namespace qvsim::services
