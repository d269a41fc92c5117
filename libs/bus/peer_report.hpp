#pragma once
// What a participant knows of the remote participants it discovered, as its vendor reported it.
// A secure start that stalls names the pair and the phase with it: a remote discovered but never
// authenticated is the Fast DDS 2.9.1 handshake stall of docs/dds.md "Secure start-up"; one
// authenticated whose endpoints still do not match stalled later (crypto tokens, endpoint
// discovery).
#include <string>
#include <vector>

namespace qvsim::bus {

enum class Authentication {
  none,        ///< an open participant: no handshake
  pending,     ///< discovered, handshake not finished
  authorized,  ///< the handshake succeeded
  refused,     ///< the handshake failed (bad identity, permissions)
};

struct PeerReport final {
  std::string name;             ///< the remote participant's name (its service)
  double discovered_s = 0.0;    ///< when first discovered, seconds after this participant was made
  Authentication authentication = Authentication::none;
  double authenticated_s = -1;  ///< when authorized or refused (same clock); -1 while pending
  bool removed = false;         ///< the remote left or its lease expired
};

/// One line for a log: "monitor: discovered at 0.41 s, authentication pending; controller:
/// discovered at 0.38 s, authorized at 0.52 s". "no remote participant discovered" when empty.
std::string describe_peers(const std::vector<PeerReport>& peers);

}  // namespace qvsim::bus
