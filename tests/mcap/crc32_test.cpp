#include "mcap/crc32.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string_view>
#include <vector>

namespace qvsim::mcap {
namespace {

std::span<const std::uint8_t> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// The CRC straight from its definition, one bit at a time: the message (each byte least
// significant bit first) divided by the reflected polynomial, register preset to all ones,
// result inverted. Shares nothing with zlib's table-driven one.
std::uint32_t crc32_bitwise(std::span<const std::uint8_t> data) {
  std::uint32_t r = 0xFFFFFFFFu;
  for (const std::uint8_t byte : data) {
    for (int bit = 0; bit < 8; ++bit) {
      const std::uint32_t in = (byte >> bit) & 1u;
      const std::uint32_t out = r & 1u;
      r >>= 1;
      if ((in ^ out) != 0) {
        r ^= 0xEDB88320u;
      }
    }
  }
  return ~r;
}

// Published check values of CRC-32/ISO-HDLC (the zlib / PNG / MCAP CRC).
TEST(Crc32, KnownVectors) {
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(bytes_of("")), 0x00000000u);
  EXPECT_EQ(crc32(bytes_of("a")), 0xE8B7BE43u);
  EXPECT_EQ(crc32(bytes_of("abc")), 0x352441C2u);
  EXPECT_EQ(crc32(bytes_of("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
  const std::vector<std::uint8_t> zeros(32, 0x00);
  EXPECT_EQ(crc32(zeros), 0x190A55ADu);
  const std::vector<std::uint8_t> ones(32, 0xFF);
  EXPECT_EQ(crc32(ones), 0xFF6CAB0Bu);
}

TEST(Crc32, MatchesBitwiseDefinitionOnRandomData) {
  std::mt19937 rng(12345);
  for (std::size_t n : {1u, 2u, 3u, 7u, 8u, 63u, 64u, 255u, 1000u, 4097u}) {
    std::vector<std::uint8_t> data(n);
    for (auto& b : data) {
      b = static_cast<std::uint8_t>(rng());
    }
    EXPECT_EQ(crc32(data), crc32_bitwise(data)) << "length " << n;
  }
}

TEST(Crc32, IncrementalEqualsOneShotAtEverySplit) {
  std::vector<std::uint8_t> data(300);
  for (std::size_t i = 0; i < data.size(); ++i) {
    data[i] = static_cast<std::uint8_t>(i * 37 + 11);
  }
  const std::uint32_t whole = crc32(data);
  const std::span<const std::uint8_t> all(data);
  for (std::size_t split = 0; split <= data.size(); ++split) {
    Crc32 crc;
    crc.update(all.first(split));
    EXPECT_EQ(crc.value(), crc32(all.first(split)));  // readable mid-stream
    crc.update(all.subspan(split));
    ASSERT_EQ(crc.value(), whole) << "split at " << split;
  }
}

TEST(Crc32, AnEmptyPieceChangesNothing) {
  // zlib's crc32_z returns 0 for a null buffer; an empty span may have one (default-constructed).
  Crc32 crc;
  crc.update(bytes_of("12345"));
  crc.update(std::span<const std::uint8_t>{});
  crc.update(bytes_of("6789"));
  EXPECT_EQ(crc.value(), 0xCBF43926u);
  EXPECT_EQ(crc32(std::span<const std::uint8_t>{}), 0u);
}

}  // namespace
}  // namespace qvsim::mcap
