// The command line every service binary shares (docs/services.md) and the bus it leads to.
#include "common/service_main.hpp"

#include <vector>

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

ServiceOptions parse(std::vector<const char*> args) {
  args.insert(args.begin(), "qvsim-test");
  return parse_service_options(static_cast<int>(args.size()), args.data());
}

TEST(ServiceOptions, DefaultsFollowTheContract) {
  const ServiceOptions o = parse({"--scenario", "s.yaml"});
  EXPECT_EQ(o.scenario_path, "s.yaml");
  EXPECT_EQ(o.backend, bus::BackendKind::fastdds);
  EXPECT_EQ(o.domain_id, 0u);
  EXPECT_EQ(o.out_dir, ".");
  EXPECT_EQ(o.log_level, spdlog::level::info);
  EXPECT_EQ(o.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_FALSE(o.help);
}

TEST(ServiceOptions, ReadsEveryOptionInBothSpellings) {
  const ServiceOptions o = parse({"--scenario=d.yaml", "--dds", "cyclone", "--domain=17", "--out", "runs/a",
                                  "--log-level", "error", "--interfaces", "127.0.0.1,10.0.0.2"});
  EXPECT_EQ(o.scenario_path, "d.yaml");
  EXPECT_EQ(o.backend, bus::BackendKind::cyclone);
  EXPECT_EQ(o.domain_id, 17u);
  EXPECT_EQ(o.out_dir, "runs/a");
  EXPECT_EQ(o.log_level, spdlog::level::err);
  EXPECT_EQ(o.interfaces, (std::vector<std::string>{"127.0.0.1", "10.0.0.2"}));
  EXPECT_TRUE(parse({"--help"}).help);
}

// qvsim run's overrides of the scenario (core::ScenarioOverrides) as flags.
TEST(ServiceOptions, ReadsTheScenarioOverrides) {
  EXPECT_EQ(parse({"--scenario", "s.yaml"}).overrides, core::ScenarioOverrides{});
  const ServiceOptions o =
      parse({"--scenario", "s.yaml", "--duration-s", "12.5", "--extra-readers", "state=2,estimate=2,measurement=1,command=1"});
  EXPECT_EQ(o.overrides.duration_s, 12.5);
  EXPECT_EQ(o.overrides.extra_readers,
            (core::ExtraReaders{.state = 2, .estimate = 2, .measurement = 1, .command = 1}));
  EXPECT_EQ(parse({"--scenario", "s.yaml", "--extra-readers=command=3"}).overrides.extra_readers,
            (core::ExtraReaders{.state = 0, .estimate = 0, .measurement = 0, .command = 3}));
  for (const char* bad : {"0", "-1", "inf", "nan", "1s", ""}) {
    EXPECT_THROW(parse({"--scenario", "s.yaml", "--duration-s", bad}), UsageError) << bad;
  }
  for (const char* bad : {"truth=1", "state", "state=", "state=-1", "state=65", "state=1x"}) {
    EXPECT_THROW(parse({"--scenario", "s.yaml", "--extra-readers", bad}), UsageError) << bad;
  }
}

TEST(ServiceOptions, RefusesWhatTheContractDoesNotAllow) {
  EXPECT_THROW(parse({}), UsageError);                                           // no scenario
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--dds", "inproc"}), UsageError);  // processes need DDS
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--domain", "233"}), UsageError);  // > kMaxDomainId
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--domain", "1x"}), UsageError);
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--log-level", "loud"}), UsageError);
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--verbose", "1"}), UsageError);
  EXPECT_THROW(parse({"--scenario"}), UsageError);  // a value is required
  EXPECT_THROW(parse({"s.yaml"}), UsageError);
}

TEST(ServiceOptions, TheBusUsesTheLockstepQosSetOnlyInLockstep) {
  const ServiceOptions o = parse({"--scenario", "s.yaml", "--domain", "5"});
  core::SimScenario s;
  s.dynamics.lockstep = true;
  bus::BusConfig c = service_bus_config(o, "dynamics", s);
  EXPECT_EQ(c.qos_set, bus::QosSet::lockstep);
  EXPECT_EQ(c.service, "dynamics");
  EXPECT_EQ(c.domain_id, 5u);
  s.dynamics.lockstep = false;
  EXPECT_EQ(service_bus_config(o, "dynamics", s).qos_set, bus::QosSet::realtime);
}

TEST(ServiceOptions, DiscoveryFlagsReachTheBus) {
  const core::SimScenario s;
  EXPECT_EQ(service_bus_config(parse({"--scenario", "s.yaml"}), "x", s).discovery.mode, bus::DiscoveryMode::multicast);
  const bus::BusConfig peers =
      service_bus_config(parse({"--scenario", "s.yaml", "--peers", "10.77.0.1,10.77.0.2"}), "x", s);
  EXPECT_EQ(peers.discovery.mode, bus::DiscoveryMode::peers);
  EXPECT_EQ(peers.discovery.peers, (std::vector<std::string>{"10.77.0.1", "10.77.0.2"}));
  const bus::BusConfig server =
      service_bus_config(parse({"--scenario", "s.yaml", "--discovery-server=10.77.0.1:11811"}), "x", s);
  EXPECT_EQ(server.discovery.mode, bus::DiscoveryMode::server);
  EXPECT_EQ(server.discovery.server_address, "10.77.0.1");
  EXPECT_EQ(server.discovery.server_port, 11811);
  for (const char* bad : {"10.77.0.1", "10.77.0.1:", ":11811", "10.77.0.1:0", "10.77.0.1:65536", "10.77.0.1:1x"}) {
    EXPECT_THROW(parse({"--scenario", "s.yaml", "--discovery-server", bad}), UsageError) << bad;
  }
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--peers", ","}), UsageError);
  EXPECT_THROW(parse({"--scenario", "s.yaml", "--peers", "10.77.0.1", "--discovery-server", "10.77.0.1:11811"}),
               UsageError);  // one mode
}

}  // namespace
}  // namespace qvsim::services
