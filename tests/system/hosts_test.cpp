// Emulated hosts: deploy/hosts/up.sh / down.sh (and `qvsim hosts`, which runs them) and a run of
// the four services spread over three host namespaces with mixed vendors
// (deploy/examples/three-hosts.yaml).
//
// Every test makes its own namespaces with a prefix unique to this process, so parallel tests
// never share one, and removes them at the end (also when an assertion fails). The machine's own
// interfaces are never touched: the tests check that the root namespace has the same links
// before and after. Needs root (CI runs as root); skipped otherwise.
//
// The three-host run must converge like a single-host one: the requirement's figures (estimate
// within 1° by 100 s of sim time, final pointing below 2°) and, since the run is in lockstep, the
// same truth_sha256 as the in-process run of the same scenario — moving the services to other
// hosts and vendors may not change a single bit of the trajectory.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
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

std::set<std::string> netns_names() {
  std::set<std::string> out;
  std::istringstream lines(output_of("ip netns list"));
  std::string line;
  while (std::getline(lines, line)) {
    out.insert(line.substr(0, line.find(' ')));
  }
  return out;
}

/// Link names of the namespace this test runs in (the machine's).
std::set<std::string> root_links() {
  std::set<std::string> out;
  std::istringstream lines(output_of("ip -o link show"));
  std::string line;
  while (std::getline(lines, line)) {
    const std::size_t a = line.find(": ");
    const std::size_t b = line.find_first_of(":@", a + 2);
    if (a != std::string::npos && b != std::string::npos) {
      out.insert(line.substr(a + 2, b - a - 2));
    }
  }
  return out;
}

std::string script(const char* name) { return std::string(QVSIM_SOURCE_DIR) + "/deploy/hosts/" + name; }

/// A namespace prefix unique to this process and label ("qh" + 5 digits + letter: 8 characters).
std::string unique_prefix(char label) { return "qh" + std::to_string(::getpid() % 100000) + label; }

/// Removes the prefix's namespaces when the test ends, however it ends.
struct HostsGuard final {
  std::string prefix;
  ~HostsGuard() { sh("bash '" + script("down.sh") + "' " + prefix + " >/dev/null 2>&1"); }
};

bool is_root() { return ::geteuid() == 0; }

TEST(Hosts, UpMakesPrivateHostsIdempotentlyAndDownRemovesThem) {
  if (!is_root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  const std::string prefix = unique_prefix('a');
  const HostsGuard guard{prefix};
  const std::set<std::string> links_before = root_links();

  ASSERT_EQ(sh("bash '" + script("up.sh") + "' 3 " + prefix + " >/dev/null"), 0);
  const std::set<std::string> names = netns_names();
  for (const std::string& ns : {prefix + "-h1", prefix + "-h2", prefix + "-h3", prefix + "-br"}) {
    EXPECT_TRUE(names.contains(ns)) << ns;
  }
  for (int i = 1; i <= 3; ++i) {
    const std::string ns = prefix + "-h" + std::to_string(i);
    const std::string addrs = output_of("ip -n " + ns + " -4 -o addr show");
    EXPECT_NE(addrs.find("inet 10.77.0." + std::to_string(i) + "/24"), std::string::npos) << ns << ": " << addrs;
    EXPECT_NE(addrs.find("lo "), std::string::npos) << ns << ": lo has no address (down?)";
    // Exactly two IPv4 addresses in a host: 127.0.0.1 and its 10.77.0.i.
    EXPECT_EQ(std::count(addrs.begin(), addrs.end(), '\n'), 2) << addrs;
    EXPECT_NE(output_of("ip -n " + ns + " -o link show lo").find("UP"), std::string::npos) << ns;
  }
  // The hosts reach each other through the bridge: a UDP datagram from h1 arrives in h3 (no ping
  // on this image: a python socket on each side, the listener bounded by its own timeout). The
  // listener touches a ready file once bound, and the sender waits for it (up to 10 s) instead of
  // guessing how long a loaded machine takes to start python; the exit code is the listener's.
  const fs::path udp = fs::temp_directory_path() / (prefix + "_udp.txt");
  const fs::path ready = fs::temp_directory_path() / (prefix + "_udp.ready");
  fs::remove(ready);
  const std::string listen = "ip netns exec " + prefix +
                             "-h3 python3 -u -c \"import pathlib,socket;s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM);"
                             "s.bind(('10.77.0.3',47999));pathlib.Path('" + ready.string() +
                             "').touch();s.settimeout(10);print(s.recvfrom(64)[0].decode())\" >'" + udp.string() +
                             "' 2>&1 & listener=$!; i=0; while [ ! -e '" + ready.string() +
                             "' ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i+1)); done; ip netns exec " + prefix +
                             "-h1 python3 -c \"import socket;socket.socket(socket.AF_INET,socket.SOCK_DGRAM)"
                             ".sendto(b'across',('10.77.0.3',47999))\"; wait $listener";
  EXPECT_EQ(sh(listen), 0);
  EXPECT_TRUE(fs::exists(ready)) << "the listener never bound";
  EXPECT_NE(output_of("cat '" + udp.string() + "'").find("across"), std::string::npos);
  fs::remove(udp);
  fs::remove(ready);

  // Idempotent: a second up changes nothing and succeeds.
  const std::string h2_before = output_of("ip -n " + prefix + "-h2 -o link show veth0");
  ASSERT_EQ(sh("bash '" + script("up.sh") + "' 3 " + prefix + " >/dev/null"), 0);
  EXPECT_EQ(output_of("ip -n " + prefix + "-h2 -o link show veth0"), h2_before);

  // Nothing of it in the machine's own namespace.
  EXPECT_EQ(root_links(), links_before);

  ASSERT_EQ(sh("bash '" + script("down.sh") + "' " + prefix + " >/dev/null"), 0);
  for (const std::string& ns : netns_names()) {
    EXPECT_NE(ns.rfind(prefix + "-", 0), 0u) << ns << " left behind";
  }
  EXPECT_EQ(sh("bash '" + script("down.sh") + "' " + prefix + " >/dev/null"), 0) << "down is idempotent";
  EXPECT_EQ(root_links(), links_before);
}

TEST(Hosts, QvsimHostsRunsTheSameScriptsAndRejectsBadInput) {
  if (!is_root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  const std::string prefix = unique_prefix('b');
  const HostsGuard guard{prefix};
  const std::string qvsim = std::string("'") + QVSIM_BINARY + "'";
  ASSERT_EQ(sh(qvsim + " hosts up 2 --prefix " + prefix + " >/dev/null"), 0);
  EXPECT_TRUE(netns_names().contains(prefix + "-h2"));
  EXPECT_FALSE(netns_names().contains(prefix + "-h3"));
  ASSERT_EQ(sh(qvsim + " hosts down --prefix " + prefix + " >/dev/null"), 0);
  EXPECT_FALSE(netns_names().contains(prefix + "-h1"));
  for (const std::string bad : {"hosts", "hosts up", "hosts up 0", "hosts up x", "hosts up 2 --prefix 'a b'",
                                "hosts up 2 --prefix waytoolongprefix", "hosts sideways"}) {
    EXPECT_EQ(sh(qvsim + " " + bad + " >/dev/null 2>&1"), 2) << bad;
  }
}

struct RunResult final {
  int exit_code = -1;
  Json summary;  // null when the run wrote none
  fs::path dir;
};

RunResult qvsim_run(const std::string& label, const std::string& flags, int timeout_s) {
  RunResult r;
  r.dir = fs::temp_directory_path() / ("qvsim_hosts_" + std::to_string(::getpid()) + "_" + label);
  fs::remove_all(r.dir);
  fs::create_directories(r.dir);
  r.exit_code = sh("timeout -k 5 " + std::to_string(timeout_s + 20) + " '" + QVSIM_BINARY + "' run '" +
                   QVSIM_SOURCE_DIR + "/scenarios/demo.yaml' " + flags + " --out '" + r.dir.string() +
                   "' --timeout " + std::to_string(timeout_s) + " >'" + (r.dir / "log.txt").string() + "' 2>&1");
  r.summary = qvsim::core::read_json_file_if_present(r.dir / "summary.json").value_or(Json());
  return r;
}

TEST(Hosts, ThreeHostMixedVendorRunConvergesLikeOneHost) {
  if (!is_root()) {
    GTEST_SKIP() << "needs root (network namespaces)";
  }
  const std::string prefix = unique_prefix('c');
  const HostsGuard guard{prefix};
  ASSERT_EQ(sh("bash '" + script("up.sh") + "' 3 " + prefix + " >/dev/null"), 0);
  constexpr double kDurationS = 300.0;  // detumble, slew and hold: the thresholds mean something
  // Recorded too (on the launcher's host): the recording must not disturb a multi-host run.
  const RunResult hosts = qvsim_run("three", "--duration 300 --domain 180 --deployment '" + std::string(QVSIM_SOURCE_DIR) +
                                           "/deploy/examples/three-hosts.yaml' --hosts-prefix " + prefix,
                              120);
  ASSERT_EQ(hosts.exit_code, 0) << qvsim::testing::see(hosts.dir / "log.txt");
  ASSERT_TRUE(hosts.summary.is_object());
  const Json& s = hosts.summary;
  EXPECT_TRUE(s.at("complete").get<bool>());
  EXPECT_EQ(s.at("namespaces").at("dynamics").get<std::string>(), prefix + "-h1");
  EXPECT_EQ(s.at("namespaces").at("sensors").get<std::string>(), prefix + "-h2");
  EXPECT_EQ(s.at("namespaces").at("controller").get<std::string>(), prefix + "-h3");
  EXPECT_EQ(s.at("services").at("sensors").at("backend").get<std::string>(), "cyclone");
  EXPECT_EQ(s.at("services").at("dynamics").at("backend").get<std::string>(), "fastdds");
  EXPECT_EQ(s.at("ticks").get<long>(), std::lround(kDurationS / 0.01) + 1);
  EXPECT_LE(s.at("attitude_converged_s").get<double>(), 100.0);
  EXPECT_LT(s.at("attitude_error_deg_final").get<double>(), 1.0);
  EXPECT_LT(s.at("pointing_error_deg_final").get<double>(), 2.0);
  EXPECT_EQ(s.at("commands_applied").get<long>(), std::lround(kDurationS / 0.1));
  EXPECT_EQ(s.at("rejected_samples").get<long>(), 0);

  // The single-host reference: every service on the in-process bus. Lockstep: bit-identical.
  const RunResult one = qvsim_run("inproc", "--no-record --duration 300 --domain 181 --dds inproc", 120);
  ASSERT_EQ(one.exit_code, 0) << qvsim::testing::see(one.dir / "log.txt");
  EXPECT_EQ(s.at("truth_sha256").get<std::string>(), one.summary.at("truth_sha256").get<std::string>());
  if (!HasFailure()) {
    fs::remove_all(hosts.dir);
    fs::remove_all(one.dir);
  }
}

TEST(Hosts, RunRefusesABadDeploymentWithExitCode2) {
  const fs::path dir = fs::temp_directory_path() / ("qvsim_hosts_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string good = std::string(QVSIM_SOURCE_DIR) + "/deploy/examples/three-hosts.yaml";
  const auto write = [&](const std::string& name, const std::string& text) {
    const fs::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  };
  const std::string no_controller = write("a.yaml",
                                          "hosts: {h1: {address: 10.77.0.1}}\n"
                                          "services: {dynamics: {host: h1}, sensors: {host: h1}, "
                                          "estimator: {host: h1}}\n");
  const std::string unknown_host = write("b.yaml",
                                         "hosts: {h1: {address: 10.77.0.1}}\n"
                                         "services: {dynamics: {host: h9}, sensors: {host: h1}, "
                                         "estimator: {host: h1}, controller: {host: h1}}\n");
  const std::string bad_address = write("c.yaml",
                                        "hosts: {h1: {address: 10.77.0.300}}\n"
                                        "services: {dynamics: {host: h1}, sensors: {host: h1}, "
                                        "estimator: {host: h1}, controller: {host: h1}}\n");
  const std::string peers = write("d.yaml",
                                  "hosts: {h1: {address: 10.77.0.1}}\ndiscovery: unicast\n"
                                  "services: {dynamics: {host: h1}, sensors: {host: h1}, "
                                  "estimator: {host: h1}, controller: {host: h1}}\n");
  for (const std::string& flags : std::vector<std::string>{"--deployment " + no_controller, "--deployment " + unknown_host, "--deployment " + bad_address,
        "--deployment " + peers, "--deployment " + good + " --dds cyclone", "--hosts-prefix x",
        "--deployment " + good + " --hosts-prefix 'bad prefix'", "--deployment " + good + " --hosts-prefix x.y"}) {
    EXPECT_EQ(sh(std::string("'") + QVSIM_BINARY + "' run " + flags + " --out '" + (dir / "out").string() +
                 "' >/dev/null 2>&1"),
              2)
        << flags;
  }
  fs::remove_all(dir);
}

}  // namespace
