#include "bus/bus_config.hpp"

#include <gtest/gtest.h>

#include "bus/bus.hpp"

namespace qvsim::bus {
namespace {

TEST(BusConfig, DefaultIsInprocLoopbackRealtime) {
  const BusConfig config;
  EXPECT_EQ(config.backend, BackendKind::inproc);
  EXPECT_EQ(config.interfaces, std::vector<std::string>{"127.0.0.1"});
  EXPECT_TRUE(loopback_only(config));
  EXPECT_FALSE(config.fastdds_shared_memory);
  EXPECT_EQ(config.qos_set, QosSet::realtime);
  EXPECT_NO_THROW(validate(config));
}

TEST(BusConfig, BackendNamesRoundTrip) {
  for (const BackendKind kind : {BackendKind::fastdds, BackendKind::cyclone, BackendKind::inproc}) {
    EXPECT_EQ(backend_from_name(backend_name(kind)), kind);
  }
  EXPECT_FALSE(backend_from_name("opendds").has_value());
}

TEST(BusConfig, LoopbackIsTheWhole127Block) {
  EXPECT_TRUE(is_loopback_ipv4("127.0.0.1"));
  EXPECT_TRUE(is_loopback_ipv4("127.255.3.4"));
  EXPECT_FALSE(is_loopback_ipv4("128.0.0.1"));
  EXPECT_FALSE(is_loopback_ipv4("10.0.0.127"));
  EXPECT_FALSE(is_loopback_ipv4("lo"));
  EXPECT_FALSE(is_loopback_ipv4("::1"));
  BusConfig multi_host;
  multi_host.interfaces = {"127.0.0.1", "10.77.0.1"};
  EXPECT_FALSE(loopback_only(multi_host));
  EXPECT_NO_THROW(validate(multi_host));  // an explicit opt-in naming its interfaces is allowed
}

TEST(BusConfig, RejectsWhatCannotWork) {
  const auto rejects = [](void (*mutate)(BusConfig&)) {
    BusConfig config;
    mutate(config);
    EXPECT_THROW(validate(config), BusError);
    EXPECT_THROW(Bus{config}, BusError);  // the Bus checks before it creates anything
  };
  rejects([](BusConfig& c) { c.domain_id = kMaxDomainId + 1; });
  rejects([](BusConfig& c) { c.service.clear(); });
  rejects([](BusConfig& c) { c.service = std::string(33, 's'); });
  rejects([](BusConfig& c) { c.interfaces.clear(); });     // no "every interface" setting
  rejects([](BusConfig& c) { c.interfaces = {"eth0"}; });  // interfaces go by address
  rejects([](BusConfig& c) { c.interfaces = {"0.0.0.0/0"}; });
  rejects([](BusConfig& c) { c.fastdds_shared_memory = true; });  // inproc backend
  BusConfig fast;
  fast.backend = BackendKind::fastdds;
  fast.fastdds_shared_memory = true;
  EXPECT_NO_THROW(validate(fast));
}

TEST(BusConfig, BadQosFileIsReportedWithItsName) {
  BusConfig config;
  config.qos_file = "/nonexistent/qvsim_qos.yaml";
  try {
    const Bus bus(config);
    ADD_FAILURE() << "a missing QoS file was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/qvsim_qos.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace qvsim::bus
