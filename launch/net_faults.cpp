#include "launch/net_faults.hpp"

#include <unistd.h>

#include <cmath>
#include <regex>
#include <stdexcept>

#include <fmt/format.h>

#include "process/child_process.hpp"
#include "process/run_to_end.hpp"

namespace qvsim::launch {
namespace {

std::string ip_path() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) {
      return p;
    }
  }
  throw std::runtime_error("network faults: iproute2's ip not found (tools/install-deps.sh installs it)");
}

}  // namespace

int run_nft(const std::string& netns, const std::vector<std::string>& args, std::string& output) {
  std::vector<std::string> argv{"netns", "exec", netns, "nft"};
  argv.insert(argv.end(), args.begin(), args.end());
  try {
    const process::Finished run = process::run_to_end(process::Tool{.program = ip_path(), .args = argv});
    output = run.out + run.err;
    return run.exit_code;
  } catch (const std::runtime_error& e) {
    output = e.what();
    return -1;
  }
}

NetFaults::NetFaults(const Deployment& deployment) : deployment_(deployment) {}

NetFaults::~NetFaults() { remove_all(); }

void NetFaults::add_table(std::uint64_t id, const std::string& netns, const std::vector<std::string>& rules) {
  const std::string table = fmt::format("qvsim_fault_{}", id);
  std::string out;
  const auto nft = [&](const std::vector<std::string>& args) {
    if (run_nft(netns, args, out) != 0) {
      throw std::runtime_error(fmt::format("nft in {} failed: {}", netns, out));
    }
  };
  nft({"add", "table", "inet", table});
  tables_.push_back(Table{id, netns, table});  // from here on remove_all() deletes it
  nft({"add", "chain", "inet", table, "in", "{ type filter hook input priority 0; policy accept; }"});
  nft({"add", "chain", "inet", table, "out", "{ type filter hook output priority 0; policy accept; }"});
  for (const std::string& rule : rules) {
    std::vector<std::string> args{"add", "rule", "inet", table};
    std::size_t start = 0;
    while (start < rule.size()) {  // the rule's words, one argument each
      const std::size_t space = rule.find(' ', start);
      const std::size_t end = space == std::string::npos ? rule.size() : space;
      args.push_back(rule.substr(start, end - start));
      start = end + 1;
    }
    nft(args);
  }
}

void NetFaults::add_loss(std::uint64_t id, const std::string& host_a, const std::string& host_b, double p) {
  const long percent = std::lround(100.0 * p);
  // nft compares `numgen random mod 100` with a value of 0..99 only: a total loss drops every
  // packet without the random test (a fraction < 0.5 % rounds to "< 0", which matches none).
  const std::string sample = percent >= 100 ? "" : fmt::format("numgen random mod 100 < {} ", percent);
  const DeploymentHost& a = deployment_.host(host_a);
  const DeploymentHost& b = deployment_.host(host_b);
  add_table(id, deployment_.netns_of(host_a), {fmt::format("in ip saddr {} {}counter drop", b.address, sample)});
  add_table(id, deployment_.netns_of(host_b), {fmt::format("in ip saddr {} {}counter drop", a.address, sample)});
}

void NetFaults::add_partition(std::uint64_t id, const std::string& host) {
  add_table(id, deployment_.netns_of(host), {"in iifname veth0 counter drop", "out oifname veth0 counter drop"});
}

bool NetFaults::remove(std::uint64_t id) {
  bool found = false;
  std::string error;
  std::erase_if(tables_, [&](const Table& t) {
    if (t.id != id) {
      return false;
    }
    found = true;
    std::string out;
    if (run_nft(t.netns, {"delete", "table", "inet", t.name}, out) != 0) {
      error += fmt::format("nft delete table {} in {} failed: {}", t.name, t.netns, out);
    }
    return true;
  });
  if (!error.empty()) {
    throw std::runtime_error(error);
  }
  return found;
}

void NetFaults::remove_all() noexcept {
  for (const Table& t : tables_) {
    std::string out;
    if (run_nft(t.netns, {"delete", "table", "inet", t.name}, out) != 0) {
      process::print_line(fmt::format("[qvsim run] warning: could not remove nft table {} in {}: {}", t.name, t.netns, out));
    }
  }
  tables_.clear();
}

std::int64_t NetFaults::dropped_packets(std::uint64_t id) const {
  std::int64_t total = -1;
  for (const Table& t : tables_) {
    if (t.id != id) {
      continue;
    }
    std::string out;
    if (run_nft(t.netns, {"list", "table", "inet", t.name}, out) != 0) {
      return -1;
    }
    static const std::regex counter("counter packets ([0-9]+)");
    for (auto it = std::sregex_iterator(out.begin(), out.end(), counter); it != std::sregex_iterator(); ++it) {
      total = std::max<std::int64_t>(total, 0) + std::stoll((*it)[1].str());
    }
  }
  return total;
}

}  // namespace qvsim::launch
