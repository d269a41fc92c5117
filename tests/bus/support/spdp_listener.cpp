#include "support/spdp_listener.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace qvsim::bus::testing {
namespace {

constexpr std::uint8_t kData = 0x15;
constexpr std::array<std::uint8_t, 4> kSpdpWriter = {0x00, 0x01, 0x00, 0xc2};
constexpr std::uint16_t kPidSentinel = 0x0001;
constexpr std::uint16_t kPidDefaultUnicast = 0x0031;
constexpr std::uint16_t kPidMetatrafficUnicast = 0x0032;
constexpr std::uint16_t kPidMetatrafficMulticast = 0x0033;
constexpr std::uint16_t kPidDefaultMulticast = 0x0048;
constexpr std::int32_t kLocatorUdpV4 = 1;

std::uint16_t u16(const std::uint8_t* p, bool little) {
  return little ? static_cast<std::uint16_t>(p[0] | (p[1] << 8)) : static_cast<std::uint16_t>((p[0] << 8) | p[1]);
}
std::uint32_t u32(const std::uint8_t* p, bool little) {
  return little ? (std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) | (std::uint32_t{p[2]} << 16) |
                   (std::uint32_t{p[3]} << 24))
                : ((std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
                   std::uint32_t{p[3]});
}

/// Walks a parameter list from p to end; calls f(pid, value, length) until the sentinel.
/// Returns the position after the sentinel, or nullptr if the list is malformed.
template <class F>
const std::uint8_t* walk_parameters(const std::uint8_t* p, const std::uint8_t* end, bool little, F&& f) {
  while (p + 4 <= end) {
    const std::uint16_t pid = u16(p, little);
    const std::uint16_t length = u16(p + 2, little);
    p += 4;
    if (pid == kPidSentinel) {
      return p;
    }
    if (p + length > end) {
      return nullptr;
    }
    f(pid, p, length);
    p += length;
  }
  return nullptr;
}

std::string vendor_name(std::uint8_t a, std::uint8_t b) {
  if (a == 1 && b == 15) {
    return "eProsima";
  }
  if (a == 1 && b == 16) {
    return "Cyclone";
  }
  return std::to_string(a) + "." + std::to_string(b);
}

}  // namespace

std::optional<Announcement> parse_spdp(const std::uint8_t* data, std::size_t size) {
  if (size < 20 || std::memcmp(data, "RTPS", 4) != 0) {
    return std::nullopt;
  }
  Announcement a;
  a.vendor = vendor_name(data[6], data[7]);
  char hex[3];
  for (std::size_t i = 8; i < 20; ++i) {
    std::snprintf(hex, sizeof(hex), "%02x", data[i]);
    a.guid_prefix += hex;
  }
  const std::uint8_t* p = data + 20;
  const std::uint8_t* const end = data + size;
  while (p + 4 <= end) {
    const std::uint8_t id = p[0];
    const std::uint8_t flags = p[1];
    const bool little = (flags & 0x01) != 0;
    const std::uint16_t length = u16(p + 2, little);
    const std::uint8_t* body = p + 4;
    const std::uint8_t* next = length == 0 ? end : body + length;  // length 0: runs to the end
    if (next > end) {
      return std::nullopt;
    }
    if (id == kData && body + 20 <= next && std::equal(kSpdpWriter.begin(), kSpdpWriter.end(), body + 8)) {
      const std::uint16_t to_inline_qos = u16(body + 2, little);
      const std::uint8_t* q = body + 4 + to_inline_qos;
      if ((flags & 0x02) != 0) {  // inline QoS precedes the payload
        q = walk_parameters(q, next, little, [](std::uint16_t, const std::uint8_t*, std::uint16_t) {});
        if (q == nullptr) {
          return std::nullopt;
        }
      }
      if ((flags & 0x04) == 0 || q + 4 > next) {
        return std::nullopt;  // no serialized data (e.g. a dispose)
      }
      const bool payload_little = q[1] == 0x03;  // PL_CDR_LE = 00 03, PL_CDR_BE = 00 02
      bool ok = true;
      walk_parameters(q + 4, next, payload_little, [&](std::uint16_t pid, const std::uint8_t* v, std::uint16_t n) {
        const bool unicast = pid == kPidDefaultUnicast || pid == kPidMetatrafficUnicast;
        const bool multicast = pid == kPidDefaultMulticast || pid == kPidMetatrafficMulticast;
        if (!unicast && !multicast) {
          return;
        }
        if (n < 24) {
          ok = false;
          return;
        }
        const auto kind = static_cast<std::int32_t>(u32(v, payload_little));
        if (kind != kLocatorUdpV4) {
          a.other.push_back("kind " + std::to_string(kind));
          return;
        }
        char text[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, v + 20, text, sizeof(text));
        (unicast ? a.unicast : a.multicast).push_back(text);
      });
      if (!ok) {
        return std::nullopt;
      }
      return a;
    }
    p = next;
  }
  return std::nullopt;
}

SpdpListener::SpdpListener(std::uint32_t domain) {
  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0) {
    throw std::runtime_error("spdp listener: socket() failed");
  }
  const int yes = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  setsockopt(fd_, SOL_SOCKET, SO_REUSEPORT, &yes, sizeof(yes));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * domain));
  local.sin_addr.s_addr = htonl(INADDR_ANY);  // a multicast receiver binds the port, not an address
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
    close(fd_);
    throw std::runtime_error("spdp listener: bind() failed");
  }
  ip_mreq group{};
  inet_pton(AF_INET, "239.255.0.1", &group.imr_multiaddr);
  inet_pton(AF_INET, "127.0.0.1", &group.imr_interface);  // on loopback only
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &group, sizeof(group)) != 0) {
    close(fd_);
    throw std::runtime_error("spdp listener: joining 239.255.0.1 on 127.0.0.1 failed");
  }
  thread_ = std::thread([this] { run(); });
}

SpdpListener::~SpdpListener() {
  stop_ = true;
  thread_.join();
  close(fd_);
}

void SpdpListener::run() {
  std::array<std::uint8_t, 65536> buffer{};
  while (!stop_) {
    pollfd pfd{fd_, POLLIN, 0};
    if (poll(&pfd, 1, 20) <= 0) {
      continue;
    }
    const ssize_t n = recv(fd_, buffer.data(), buffer.size(), 0);
    if (n <= 0) {
      continue;
    }
    if (std::optional<Announcement> a = parse_spdp(buffer.data(), static_cast<std::size_t>(n))) {
      const std::lock_guard lock(mutex_);
      seen_[a->guid_prefix] = std::move(*a);
    }
  }
}

std::vector<Announcement> SpdpListener::wait_for(const std::set<std::string>& vendors,
                                                 std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    {
      const std::lock_guard lock(mutex_);
      std::set<std::string> heard;
      for (const auto& [guid, a] : seen_) {
        heard.insert(a.vendor);
      }
      if (std::includes(heard.begin(), heard.end(), vendors.begin(), vendors.end()) ||
          std::chrono::steady_clock::now() > deadline) {
        std::vector<Announcement> out;
        for (const auto& [guid, a] : seen_) {
          out.push_back(a);
        }
        return out;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace qvsim::bus::testing
