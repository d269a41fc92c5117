#pragma once
// How a Bus is made: which backend, which domain, which QoS set, which network interfaces.
//
// Network rule (docs/dds.md): by default a participant may use the loopback interface only
// (interfaces = {"127.0.0.1"}; Fast DDS gets a UDPv4 transport whitelisted to it with the
// built-in transports off, Cyclone DDS a <NetworkInterface address=.../> list). Running across
// hosts is an explicit opt-in that names the local interface addresses to use; there is no
// "all interfaces" setting. Vendor environment variables (CYCLONEDDS_URI,
// FASTRTPS_DEFAULT_PROFILES_FILE) do not change a qvsim participant.
#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bus/qos_profile.hpp"
#include "messages/validation.hpp"

namespace qvsim::bus {

/// Participant lease on both vendors (announced every lease/5): a killed participant's endpoints
/// are unmatched within this time.
inline constexpr std::chrono::seconds kParticipantLease{5};

/// Fast DDS's initial SPDP announcements: kInitialAnnouncements of them, kInitialAnnouncementPeriod
/// apart (vendor default 5 at 100 ms), so that participants that start within a second of each
/// other learn of each other within 50 ms (fastdds_backend.cpp says why; issue 17).
inline constexpr std::uint32_t kInitialAnnouncements = 20;
inline constexpr std::chrono::milliseconds kInitialAnnouncementPeriod{50};

/// A bus that cannot be made or used as asked; what() says why.
class BusError final : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class BackendKind { fastdds, cyclone, inproc };

std::string_view backend_name(BackendKind kind);  ///< "fastdds", "cyclone", "inproc"
std::optional<BackendKind> backend_from_name(std::string_view name);

/// Highest DDS domain id whose RTPS UDP ports (7400 + 250·id + ...) fit in 16 bits.
inline constexpr std::uint32_t kMaxDomainId = 232;

/// How participants find each other (docs/dds.md "Multi-host (opt-in)").
///   multicast: SPDP multicast on the configured interfaces (the vendors' default protocol).
///   peers:     SPDP by unicast only, to the listed IPv4 addresses (the other hosts; 127.0.0.1 for
///              this host), multicast off. Both vendors; no port is named: each side probes the
///              discovery ports of participant indices 0..kMaxPeerParticipantIndex on every peer
///              (7410 + 250·domain + 2·index).
///   server:    a Fast DDS discovery server at server_address:server_port (`fastdds discovery -i 0
///              -l ADDR -p PORT`); the participant is its client. Fast DDS only: Cyclone DDS does not
///              speak that protocol, so a Cyclone bus with it is an error.
enum class DiscoveryMode { multicast, peers, server };

/// Highest participant index a peer is probed for: how many participants (of both vendors, one
/// per Cyclone domain of a process) one host may hold on a domain and still be found.
inline constexpr std::uint32_t kMaxPeerParticipantIndex = 19;

struct Discovery final {
  DiscoveryMode mode = DiscoveryMode::multicast;
  std::vector<std::string> peers;    ///< mode peers: IPv4 unicast addresses, at least one
  std::string server_address;        ///< mode server: IPv4 unicast address of the server
  std::uint16_t server_port = 11811; ///< mode server: its UDP port (fastdds discovery's default)
};

std::string_view discovery_name(DiscoveryMode mode);  ///< "multicast", "peers", "server"

/// DDS Security (bus/security.hpp): the keystore folder `qvsim keystore init` made and the
/// identity (a folder in it) this participant authenticates as.
struct SecurityConfig final {
  std::string keystore;  ///< DIR (relative paths are taken from the working directory)
  std::string identity;  ///< e.g. "dynamics"
};

struct BusConfig final {
  BackendKind backend = BackendKind::inproc;
  std::uint32_t domain_id = 0;    ///< 0..kMaxDomainId; inproc buses meet by domain id too
  std::string service = "qvsim";  ///< stamped into Header.source; 1..32 printable chars
  std::string qos_file;           ///< empty: the compiled-in deploy/qos/qvsim_qos.yaml
  QosSet qos_set = QosSet::realtime;
  /// IPv4 addresses of the local interfaces DDS may use. Default: loopback only. Anything else
  /// is the multi-host opt-in.
  std::vector<std::string> interfaces = {"127.0.0.1"};
  bool fastdds_shared_memory = false;  ///< opt in to Fast DDS's SHM transport (same host only)
  Discovery discovery;                 ///< default: multicast
  messages::ValidationLimits limits;   ///< what every reader of this bus accepts
  /// Authenticated, access-controlled and encrypted (fastdds, cyclone); none: an open participant.
  /// The in-process backend refuses it (nothing goes over a wire there to protect).
  std::optional<SecurityConfig> security;
};

/// Throws BusError: domain id out of range, bad service name, no interfaces or one that is not
/// an IPv4 address, shared memory asked of a backend other than fastdds; discovery peers that are
/// missing or not IPv4 unicast addresses, a server address or port that cannot be one, a server
/// asked of a Cyclone bus, peers or a server asked of the inproc backend, and (network rule) a
/// peer or server off loopback while the interfaces are loopback only.
void validate(const BusConfig& config);

/// Throws BusError naming the first configured address that no local interface has (a typo in
/// a multi-host opt-in would otherwise give a participant that silently hears nothing).
void require_local_interfaces(const BusConfig& config);

/// True if every configured interface is in 127.0.0.0/8.
bool loopback_only(const BusConfig& config);

/// True for a dotted-quad IPv4 address in 127.0.0.0/8.
bool is_loopback_ipv4(std::string_view address);

}  // namespace qvsim::bus
