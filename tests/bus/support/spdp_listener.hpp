#pragma once
// An independent observer for the network-rule test: it listens (never sends) on the loopback
// interface for RTPS SPDP participant announcements of one domain and decodes the locators each
// participant announces, straight from the wire (RTPS 2.x: DATA submessage of the SPDP writer
// 0x000100c2, PL_CDR parameter list, PIDs 0x31/0x32 unicast and 0x33/0x48 multicast locators).
// No vendor code is involved, so no vendor can rewrite or drop what it sees (Fast DDS, used as a
// probe, silently drops remote locators that are local addresses outside its own whitelist).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace qvsim::bus::testing {

struct Announcement final {
  std::string vendor;                  ///< "eProsima", "Cyclone", or "a.b"
  std::string guid_prefix;             ///< hex
  std::vector<std::string> unicast;    ///< IPv4 addresses of default + metatraffic unicast locators
  std::vector<std::string> multicast;  ///< multicast locator addresses
  std::vector<std::string> other;      ///< locators that are not UDPv4 ("kind N")
};

/// Decodes one RTPS message; an SPDP participant announcement gives its locators.
std::optional<Announcement> parse_spdp(const std::uint8_t* data, std::size_t size);

class SpdpListener final {
 public:
  /// Joins 239.255.0.1 on 127.0.0.1 at the domain's SPDP port (7400 + 250 · domain).
  /// Throws std::runtime_error if the socket cannot be set up.
  explicit SpdpListener(std::uint32_t domain);
  ~SpdpListener();
  SpdpListener(const SpdpListener&) = delete;
  SpdpListener& operator=(const SpdpListener&) = delete;

  /// Waits until participants of all `vendors` were heard or the timeout passes; returns the
  /// latest announcement of every participant heard.
  std::vector<Announcement> wait_for(const std::set<std::string>& vendors, std::chrono::milliseconds timeout);

 private:
  void run();

  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::map<std::string, Announcement> seen_;  // by GUID prefix
  std::thread thread_;
};

}  // namespace qvsim::bus::testing
