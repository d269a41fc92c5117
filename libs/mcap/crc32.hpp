#pragma once
// CRC-32 as MCAP uses it (the zlib / IEEE 802.3 CRC, CRC-32/ISO-HDLC), computed by zlib's
// crc32_z(). Check value: crc32("123456789") = 0xCBF43926.
#include <cstdint>
#include <span>

namespace qvsim::mcap {

/// Running CRC-32 over a byte stream fed in pieces; value() may be read at any point and the
/// stream continued, so one instance can checksum a whole file as it is written.
class Crc32 final {
 public:
  void update(std::span<const std::uint8_t> bytes);
  /// CRC-32 of every byte passed to update() so far (0 for none).
  std::uint32_t value() const { return value_; }

 private:
  std::uint32_t value_ = 0;  // zlib continues from the finished CRC of the bytes so far
};

/// One-shot CRC-32 of `bytes`.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

}  // namespace qvsim::mcap
