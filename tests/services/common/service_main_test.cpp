// The command line every service binary shares (docs/services.md) and the bus it leads to.
#include "common/service_main.hpp"

#include <optional>
#include <string>
#include <utility>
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

/// The UsageError parse() throws, as text ("" if it did not throw).
std::string refusal(std::vector<const char*> args) {
  try {
    parse(std::move(args));
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

// The words a person reads (libs/cli, the same as every qvsim verb): the flag, then the reason.
TEST(ServiceOptions, AUsageErrorNamesTheFlagAndTheReason) {
  EXPECT_EQ(refusal({}), "--scenario: required");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--domain", "233"}), "--domain: must be <= 232, got '233'");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--verbose"}), "--verbose: unknown flag");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "extra"}), "unexpected argument 'extra'");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--out"}), "--out: missing value DIR");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--out", "--resume"}), "--out: missing value DIR");
  EXPECT_EQ(refusal({"--scenario", "a.yaml", "--scenario", "b.yaml"}), "--scenario: given more than once");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--dds", "inproc"}),
            "--dds: expected fastdds or cyclone, got 'inproc' (inproc is in-process only: use qvsim run --dds inproc)");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--identity", "x"}), "--identity: only with --secure DIR");
  EXPECT_EQ(refusal({"--scenario", "s.yaml", "--rejoin-tick", "-1"}), "--rejoin-tick: must be >= 0, got '-1'");
}

TEST(ServiceOptions, TheHelpIsGeneratedFromTheFlags) {
  const ServiceOptions o = parse({"--scenario", "s.yaml", "-h"});
  ASSERT_TRUE(o.help);
  for (const char* flag : {"--scenario", "--dds", "--domain", "--out", "--log-level", "--interfaces", "--peers",
                           "--discovery-server", "--resume", "--rejoin-tick", "--duration-s", "--extra-readers",
                           "--secure", "--identity"}) {
    EXPECT_NE(o.help_text.find(flag), std::string::npos) << flag;
  }
  EXPECT_NE(o.help_text.find("qvsim-service"), std::string::npos);
}

// A binary's own flags (the recorder's) join the shared ones on one command line.
TEST(ServiceOptions, ExtraFlagsAreParsedAndCheckedWithTheSharedOnes) {
  std::optional<std::string> file;
  bool checked = false;
  ExtraFlags extra;
  extra.declare = [&](cli::Command app) { cli::add_text(app, "--file", file, "NAME", "a file"); };
  extra.check = [&] {
    checked = true;
    if (file && file->find('/') != std::string::npos) {
      throw UsageError("--file", "a plain file name");
    }
  };
  std::vector<const char*> args = {"qvsim-recorder", "--scenario", "s.yaml", "--file", "x.mcap", "--domain", "3"};
  const ServiceOptions o = parse_service_options(static_cast<int>(args.size()), args.data(), "recorder", extra);
  EXPECT_EQ(file, std::optional<std::string>("x.mcap"));
  EXPECT_EQ(o.domain_id, 3u);
  EXPECT_TRUE(checked);
  args[4] = "a/x.mcap";
  EXPECT_THROW(parse_service_options(static_cast<int>(args.size()), args.data(), "recorder", extra), UsageError);
  args[3] = "--fil";
  EXPECT_THROW(parse_service_options(static_cast<int>(args.size()), args.data(), "recorder", extra), UsageError);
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
