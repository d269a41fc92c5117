#include "mcap/crc32.hpp"

#include <zlib.h>

namespace qvsim::mcap {

void Crc32::update(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) {
    return;  // zlib reads a null buffer as "start again" and returns 0, and an empty span may be one
  }
  // crc32_z takes a size_t length (zlib ≥ 1.2.9); its result fits the 32 bits it computes.
  value_ = static_cast<std::uint32_t>(::crc32_z(value_, bytes.data(), bytes.size()));
}

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  Crc32 crc;
  crc.update(bytes);
  return crc.value();
}

}  // namespace qvsim::mcap
