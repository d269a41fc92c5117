// Behaviour of the two DDS backends beyond the round trips: configuration errors are reported
// before anything is created, Cyclone's one-domain-per-id rule is handled, endpoints outlive
// their Bus, and the transport report follows the configuration.
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bus/cyclone/cyclone_backend.hpp"
#include "support/dds_fixture.hpp"
#include "support/samples.hpp"

namespace qvsim::bus {
namespace {

using testing::same;
using testing::valid_sample;

TEST(DdsBackend, AnAddressNoInterfaceHasIsAnError) {
  for (const BackendKind backend : {BackendKind::fastdds, BackendKind::cyclone}) {
    BusConfig config = testing::dds_config(backend, 42, "typo");
    config.interfaces = {"203.0.113.77"};  // TEST-NET-3: on no interface
    try {
      const Bus bus(config);
      ADD_FAILURE() << backend_name(backend) << " accepted an address no interface has";
    } catch (const BusError& e) {
      EXPECT_NE(std::string(e.what()).find("203.0.113.77"), std::string::npos) << e.what();
    }
  }
}

TEST(DdsBackend, CycloneBusesOfOneDomainShareItAndMustAgree) {
  const Bus a(testing::dds_config(BackendKind::cyclone, 43, "a"));
  const Bus b(testing::dds_config(BackendKind::cyclone, 43, "b"));  // same configuration: shared
  auto reader = b.reader<messages::Event>();
  auto writer = a.writer<messages::Event>();
  ASSERT_TRUE(writer.wait_for_readers(1, testing::kMatchTimeout));
  const auto sent = valid_sample<messages::Event>(2);
  ASSERT_TRUE(writer.write_raw(sent));
  const auto got = testing::collect(reader, 1, std::chrono::milliseconds(5000));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(same(got[0], sent));

  BusConfig other = testing::dds_config(BackendKind::cyclone, 43, "c");
  other.interfaces = {"127.0.0.1", "127.0.0.1"};  // a different configuration string
  EXPECT_THROW(Bus{other}, BusError);
}

TEST(DdsBackend, CycloneDomainIsRecreatedAfterItsLastBus) {
  for (int round = 0; round < 3; ++round) {
    const Bus bus(testing::dds_config(BackendKind::cyclone, 44, "again"));
    auto writer = bus.writer<messages::Event>();
    EXPECT_TRUE(writer.write_raw(valid_sample<messages::Event>(1)));
  }
}

TEST(DdsBackend, EndpointsOutliveTheirBus) {
  for (const BackendKind backend : {BackendKind::fastdds, BackendKind::cyclone}) {
    const std::uint32_t domain = backend == BackendKind::fastdds ? 45 : 46;
    std::optional<Writer<messages::FaultCommand>> writer;
    std::optional<Reader<messages::FaultCommand>> reader;
    {
      const Bus out(testing::dds_config(backend, domain, "w"));
      const Bus in(testing::dds_config(backend, domain, "r"));
      writer.emplace(out.writer<messages::FaultCommand>());
      reader.emplace(in.reader<messages::FaultCommand>());
    }
    ASSERT_TRUE(writer->wait_for_readers(1, testing::kMatchTimeout));
    const auto sent = valid_sample<messages::FaultCommand>(3);
    ASSERT_TRUE(writer->write_raw(sent));
    const auto got = testing::collect(*reader, 1, std::chrono::milliseconds(5000));
    ASSERT_EQ(got.size(), 1u) << backend_name(backend);
    EXPECT_TRUE(same(got[0], sent));
  }
}

TEST(DdsBackend, SharedMemoryIsAnOptInOfFastDds) {
  BusConfig config = testing::dds_config(BackendKind::fastdds, 47, "shm");
  config.fastdds_shared_memory = true;
  const Bus bus(config);
  const TransportReport report = bus.transport();
  EXPECT_TRUE(report.shared_memory);
  EXPECT_FALSE(report.builtin_transports);
  EXPECT_EQ(report.interfaces, std::vector<std::string>{"127.0.0.1"});
}

TEST(DdsBackend, CycloneConfigNamesEveryOptedInInterface) {
  BusConfig config;
  config.interfaces = {"127.0.0.1", "10.77.0.1"};
  const std::string xml = cyclone_domain_config(config);
  EXPECT_NE(xml.find("<NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<NetworkInterface address=\"10.77.0.1\" multicast=\"default\"/>"), std::string::npos);
}

}  // namespace
}  // namespace qvsim::bus
