#pragma once
// Network faults between the emulated hosts of a --deployment run (deploy/hosts/up.sh), made with
// nftables inside the hosts' network namespaces (`ip netns exec NS nft ...`): the kernel here has
// no netem, and the namespaces are the launcher's own, so nothing outside them is touched.
//
//   loss A B p   in A's namespace: drop a fraction p of the packets from B's address, and in B's
//                of those from A's (each direction on input; nft's `numgen random mod 100 < P`,
//                P = round(100 p) percent, every packet for p = 1; dds_notes.md §4);
//   partition H  in H's namespace: drop everything in and out on its veth0 (the link to the
//                bridge), so its services still reach each other over loopback but no other host.
// Each fault gets its own table (inet qvsim_fault_<id>) in each namespace it touches, so one
// fault is removed without touching another: `nft delete table`. Every table still present is
// removed by remove_all(), which the destructor calls (the launcher's normal end, a failure, or
// Ctrl-C all unwind through it; a SIGKILLed launcher leaves them to `qvsim hosts down`, which
// deletes the namespaces).
#include <cstdint>
#include <string>
#include <vector>

#include "launch/deployment.hpp"

namespace qvsim::launch {

class NetFaults final {
 public:
  explicit NetFaults(const Deployment& deployment);
  ~NetFaults();
  NetFaults(const NetFaults&) = delete;
  NetFaults& operator=(const NetFaults&) = delete;

  /// Packet loss p in [0, 1] both ways between hosts a and b (names of the deployment). Throws
  /// std::runtime_error if nft fails (the message has its output).
  void add_loss(std::uint64_t id, const std::string& host_a, const std::string& host_b, double p);
  /// Cuts host h off from every other host.
  void add_partition(std::uint64_t id, const std::string& host);
  /// Removes fault `id` (false if it was not there). Throws if nft fails.
  bool remove(std::uint64_t id);
  /// Removes every fault; logs, does not throw.
  void remove_all() noexcept;
  /// Packets the rules of fault `id` dropped so far (nft's counters), or -1 if unknown.
  std::int64_t dropped_packets(std::uint64_t id) const;

 private:
  struct Table {
    std::uint64_t id;
    std::string netns;
    std::string name;
  };
  void add_table(std::uint64_t id, const std::string& netns, const std::vector<std::string>& rules);

  const Deployment& deployment_;
  std::vector<Table> tables_;
};

/// Runs `ip netns exec NETNS nft ARGS...`; returns its exit code and puts stdout+stderr in `output`.
int run_nft(const std::string& netns, const std::vector<std::string>& args, std::string& output);

}  // namespace qvsim::launch
