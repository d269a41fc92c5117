// Discovery on a network without multicast: three emulated hosts (deploy/hosts/up.sh) whose
// namespaces drop every IPv4 multicast packet (deploy/hosts/block-multicast.sh, nftables).
//   - the default multicast deployment (deploy/examples/three-hosts.yaml) does not get going: no
//     tick is run within a short bound, and the nftables counters show dropped multicast (the
//     block is what stopped it);
//   - static unicast peers, Fast DDS and Cyclone mixed (three-hosts-peers.yaml), and a Fast DDS
//     discovery server started by `qvsim run` (three-hosts-discovery-server.yaml, all Fast DDS)
//     converge like the existing three-host multicast test (tests/system/hosts_test.cpp): the
//     requirement's figures, and the truth_sha256 of the in-process run of the same scenario
//     (lockstep: moving the services and changing discovery may not change a bit of the
//     trajectory);
//   - `qvsim run` refuses bad discovery settings with exit code 2 and the reason (a server with a
//     cyclone service, bad peers, bad server host or port).
// Each test makes its own namespaces ("qvd6" + label + 3 pid digits) and removes them at the end.
// Needs root; skipped otherwise. Domain ids 195–197. The dynamics' log gives the time from its
// bus's creation until all its peers matched ("starting" to "running"); the tests print it.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/shell.hpp"
#include "core/json_file.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::core::Json;

using qvsim::testing::output_of;
using qvsim::testing::sh;

std::string source(const std::string& relative) { return std::string(QVSIM_SOURCE_DIR) + "/" + relative; }

bool is_root() { return ::geteuid() == 0; }

/// Three hosts with multicast blocked; removed when the test ends, however it ends.
struct BlockedHosts final {
  std::string prefix;
  explicit BlockedHosts(char label) : prefix("qvd6" + std::string(1, label) + std::to_string(::getpid() % 1000)) {}
  bool up() const {
    return sh("bash '" + source("deploy/hosts/up.sh") + "' 3 " + prefix + " >/dev/null") == 0 &&
           sh("bash '" + source("deploy/hosts/block-multicast.sh") + "' " + prefix + " >/dev/null") == 0;
  }
  /// Multicast packets the nftables rules of host i dropped (in + out).
  long dropped(int host) const {
    const std::string rules =
        output_of("ip netns exec " + prefix + "-h" + std::to_string(host) + " nft list table inet qvsim_multicast");
    const std::regex counter(R"(counter packets (\d+))");
    long total = 0;
    for (auto it = std::sregex_iterator(rules.begin(), rules.end(), counter); it != std::sregex_iterator(); ++it) {
      total += std::stol((*it)[1]);
    }
    return total;
  }
  ~BlockedHosts() { sh("bash '" + source("deploy/hosts/down.sh") + "' " + prefix + " >/dev/null 2>&1"); }
};

struct RunResult final {
  int exit_code = -1;
  Json summary;  // null when the run wrote none
  fs::path dir;
  std::string log() const { return output_of("cat '" + (dir / "log.txt").string() + "'"); }
};

/// `timeout_s` is qvsim run's --timeout; the whole command is killed `grace_s` after it.
RunResult qvsim_run(const std::string& label, const std::string& flags, int timeout_s, int grace_s = 20) {
  RunResult r;
  r.dir = fs::temp_directory_path() / ("qvsim_discovery_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  r.exit_code = sh("timeout -k 5 " + std::to_string(timeout_s + grace_s) + " '" + QVSIM_BINARY + "' run '" +
                   source("scenarios/demo.yaml") + "' " + flags + " --out '" + r.dir.string() + "' --timeout " +
                   std::to_string(timeout_s) + " >'" + (r.dir / "log.txt").string() + "' 2>&1");
  r.summary = qvsim::core::read_json_file_if_present(r.dir / "summary.json").value_or(Json());
  return r;
}

/// Seconds from the dynamics' "starting" (its bus made) to "running" (every peer matched).
std::optional<double> dynamics_discovery_s(const std::string& log) {
  const std::regex line(R"(\[(\d\d):(\d\d):(\d\d)\.(\d\d\d)\] \[dynamics\] \[info\] (starting|running))");
  std::optional<double> start;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    const double t = std::stoi(m[1]) * 3600.0 + std::stoi(m[2]) * 60.0 + std::stoi(m[3]) + std::stoi(m[4]) / 1000.0;
    if (m[5] == "starting") {
      start = t;
    } else if (start) {
      return t - *start;
    }
  }
  return std::nullopt;
}

constexpr double kDurationS = 300.0;  // detumble, slew and hold: the thresholds mean something

/// The checks of hosts_test.cpp's three-host run, against an in-process run of the same scenario.
void expect_converges_like_one_host(const RunResult& hosts, const std::string& prefix, const char* what) {
  ASSERT_EQ(hosts.exit_code, 0) << qvsim::testing::see(hosts.dir / "log.txt");
  ASSERT_TRUE(hosts.summary.is_object());
  const Json& s = hosts.summary;
  EXPECT_TRUE(s.at("complete").get<bool>());
  EXPECT_EQ(s.at("namespaces").at("dynamics").get<std::string>(), prefix + "-h1");
  EXPECT_EQ(s.at("namespaces").at("controller").get<std::string>(), prefix + "-h3");
  EXPECT_EQ(s.at("ticks").get<long>(), std::lround(kDurationS / 0.01) + 1);
  EXPECT_LE(s.at("attitude_converged_s").get<double>(), 100.0);
  EXPECT_LT(s.at("attitude_error_deg_final").get<double>(), 1.0);
  EXPECT_LT(s.at("pointing_error_deg_final").get<double>(), 2.0);
  EXPECT_EQ(s.at("commands_applied").get<long>(), std::lround(kDurationS / 0.1));
  EXPECT_EQ(s.at("rejected_samples").get<long>(), 0);
  if (const std::optional<double> t = dynamics_discovery_s(hosts.log())) {
    std::printf("[ %s ] dynamics matched every peer %.3f s after its bus was made\n", what, *t);
  }

  const RunResult one = qvsim_run(std::string(what) + "_inproc", "--no-record --duration 300 --domain 195 --dds inproc", 120);
  ASSERT_EQ(one.exit_code, 0) << qvsim::testing::see(one.dir / "log.txt");
  EXPECT_EQ(s.at("truth_sha256").get<std::string>(), one.summary.at("truth_sha256").get<std::string>());
  if (!::testing::Test::HasFailure()) {
    fs::remove_all(hosts.dir);
    fs::remove_all(one.dir);
  }
}

// About 25 s: the Cyclone DDS services, though done, do not exit on SIGINT when their multicast
// sends are refused (EPERM from nftables) and are killed after qvsim run's 10 s grace.
TEST(SlowDiscovery, MulticastDeploymentDoesNotDiscoverWithMulticastBlocked) {
  if (!is_root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  const BlockedHosts hosts('a');
  ASSERT_TRUE(hosts.up());
  // Bounded: 4 s is four SPDP periods (participants announce every second) and more than three
  // times what the peers and server runs below need to match (about 1.1 s).
  const RunResult r = qvsim_run("multicast", "--no-record --duration 300 --domain 195 --deployment '" +
                                                 source("deploy/examples/three-hosts.yaml") + "' --hosts-prefix " +
                                                 hosts.prefix,
                                4, 40);
  EXPECT_EQ(r.exit_code, 1) << qvsim::testing::see(r.dir / "log.txt");
  ASSERT_TRUE(r.summary.is_object()) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_FALSE(r.summary.at("complete").get<bool>());
  // The dynamics never left its wait for peers: not one step, not one state sample.
  const Json dynamics = qvsim::core::read_json_file(r.dir / "dynamics.json");
  EXPECT_EQ(dynamics.at("steps").get<long>(), 0) << "the services found each other despite the block";
  EXPECT_EQ(dynamics.at("topics").at("qvsim/state").at("published").get<long>(), 0);
  EXPECT_EQ(r.summary.at("estimates_matched").get<long>(), 0);
  for (int h = 1; h <= 3; ++h) {
    EXPECT_GT(hosts.dropped(h), 0) << "host " << h << ": no multicast was dropped, so the block did nothing";
  }
  if (!HasFailure()) {
    fs::remove_all(r.dir);
  }
}

TEST(Discovery, ThreeHostMixedVendorRunWithStaticPeersConverges) {
  if (!is_root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  const BlockedHosts hosts('b');
  ASSERT_TRUE(hosts.up());
  const RunResult r = qvsim_run("peers", "--duration 300 --domain 196 --deployment '" +
                                             source("deploy/examples/three-hosts-peers.yaml") + "' --hosts-prefix " +
                                             hosts.prefix,
                                120);
  ASSERT_TRUE(r.summary.is_object()) << qvsim::testing::see(r.dir / "log.txt");
  EXPECT_EQ(r.summary.at("services").at("sensors").at("backend").get<std::string>(), "cyclone");
  EXPECT_EQ(r.summary.at("services").at("dynamics").at("backend").get<std::string>(), "fastdds");
  for (int h = 1; h <= 3; ++h) {
    EXPECT_EQ(hosts.dropped(h), 0) << "host " << h << ": a peers participant sent or was sent multicast";
  }
  expect_converges_like_one_host(r, hosts.prefix, "peers");
}

TEST(Discovery, ThreeHostFastDdsRunWithADiscoveryServerConverges) {
  if (!is_root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  if (sh("command -v fast-discovery-server >/dev/null 2>&1") != 0) {
    if (qvsim::testing::tooling_promised()) {
      FAIL() << "fast-discovery-server is missing (CI=true: tools/install-deps.sh installs fastdds-tools)";
    }
    GTEST_SKIP() << "fast-discovery-server (fastdds-tools) is not installed";
  }
  const BlockedHosts hosts('c');
  ASSERT_TRUE(hosts.up());
  const RunResult r = qvsim_run("server", "--duration 300 --domain 197 --deployment '" +
                                              source("deploy/examples/three-hosts-discovery-server.yaml") +
                                              "' --hosts-prefix " + hosts.prefix,
                                120);
  ASSERT_TRUE(r.summary.is_object()) << qvsim::testing::see(r.dir / "log.txt");
  // The launcher started the server in h1 and stopped it at the end.
  const std::string log = r.log();
  EXPECT_NE(log.find("[discovery-server]"), std::string::npos) << "the server's output is not in the log";
  EXPECT_NE(log.find("Server is running"), std::string::npos);
  EXPECT_EQ(output_of("ip netns pids " + hosts.prefix + "-h1"), "") << "something still runs in h1";
  for (int h = 1; h <= 3; ++h) {
    EXPECT_EQ(hosts.dropped(h), 0) << "host " << h << ": a client or the server sent or was sent multicast";
  }
  expect_converges_like_one_host(r, hosts.prefix, "server");
}

/// "d<i>.yaml" (built by appending: GCC 12's -Wrestrict misfires on "d" + std::to_string(i)).
std::string fmt_name(int i) {
  std::string name = "d";
  name += std::to_string(i);
  name += ".yaml";
  return name;
}

TEST(Discovery, RunRefusesBadDiscoverySettingsWithTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_discovery_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string services_fast =
      "services: {dynamics: {host: h1}, sensors: {host: h1}, estimator: {host: h1}, controller: {host: h1}}\n";
  const std::string hosts = "hosts: {h1: {address: 10.77.0.1}, h2: {address: 10.77.0.2}}\n";
  struct Case final {
    std::string discovery;
    std::string services;
    std::string reason;
  };
  const std::vector<Case> cases = {
      {"{server: {host: h1}}",
       "services: {dynamics: {host: h1}, sensors: {host: h2, dds: cyclone}, estimator: {host: h1}, "
       "controller: {host: h1}}\n",
       "service 'sensors' runs on cyclone, which cannot use a Fast DDS discovery server"},
      {"{server: {host: h9}}", services_fast, "'h9' is not one of the hosts"},
      {"{server: {host: h1, port: 0}}", services_fast, "expected a UDP port 1..65535"},
      {"{server: {host: h1, port: 70000}}", services_fast, "expected a UDP port 1..65535"},
      {"{server: {host: h1, address: 10.77.0.1}}", services_fast, "key 'discovery.server.address': unknown key"},
      {"{peers: [10.77.0.2, 10.77.0.999]}", services_fast, "'10.77.0.999' is not an IPv4 address"},
      {"{peers: []}", services_fast, "expected a non-empty list, got an empty one"},
      {"{peers: everyone}", services_fast, "expected auto or a list"},
      {"{peers: auto, server: {host: h1}}", services_fast, "expected multicast, {peers: auto}"},
      {"broadcast", services_fast, "expected multicast, {peers: auto}"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const fs::path file = dir / fmt_name(i++);
    std::ofstream(file) << hosts << "discovery: " << c.discovery << "\n" << c.services;
    const std::string cmd = std::string("'") + QVSIM_BINARY + "' run --deployment '" + file.string() + "' --out '" +
                            (dir / "out").string() + "' 2>&1";
    const std::string out = output_of(cmd);
    EXPECT_EQ(sh(cmd + " >/dev/null"), 2) << c.discovery;
    EXPECT_NE(out.find(c.reason), std::string::npos) << c.discovery << ": " << out;
  }
  fs::remove_all(dir);
}

}  // namespace
