#include "bus/peer_report.hpp"

#include <cstdio>

namespace qvsim::bus {
namespace {

std::string seconds(const char* what, double s) {
  char out[64];
  std::snprintf(out, sizeof out, "%s %.2f s", what, s);
  return out;
}

}  // namespace

std::string describe_peers(const std::vector<PeerReport>& peers) {
  if (peers.empty()) {
    return "no remote participant discovered";
  }
  std::string out;
  for (const PeerReport& p : peers) {
    if (!out.empty()) {
      out += "; ";
    }
    out += (p.name.empty() ? std::string("(unnamed)") : p.name) + ": " + seconds("discovered at", p.discovered_s);
    switch (p.authentication) {
      case Authentication::none:
        break;
      case Authentication::pending:
        out += ", authentication pending";
        break;
      case Authentication::authorized:
        out += ", " + seconds("authorized at", p.authenticated_s);
        break;
      case Authentication::refused:
        out += ", " + seconds("refused at", p.authenticated_s);
        break;
    }
    if (p.removed) {
      out += ", since removed";
    }
  }
  return out;
}

}  // namespace qvsim::bus
