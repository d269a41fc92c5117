// SHA-256 (libcrypto underneath) against the FIPS 180-2 example digests, incremental = one-shot,
// and the running state a checkpoint stores: FIPS 180-4's chaining values, checked against a
// block whose state is a known digest, in the text form checkpoints have always had.
#include "common/sha256.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

namespace qvsim::services {
namespace {

std::string digest_of(std::string_view text) {
  Sha256 sha;
  sha.update(std::as_bytes(std::span<const char>(text.data(), text.size())));
  return sha.hex_digest();
}

TEST(Sha256, MatchesTheFipsExamples) {
  EXPECT_EQ(digest_of(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(digest_of("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // 56 bytes: the padding needs a second block.
  EXPECT_EQ(digest_of("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(digest_of(std::string(1'000'000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, OneMillionAsInPiecesMatchTheFipsExample) {
  // Pieces of every size from 1 to 97 bytes, so that the block boundaries fall everywhere.
  const std::string a(1000, 'a');
  Sha256 sha;
  std::size_t fed = 0;
  for (std::size_t piece = 1; fed < 1'000'000; piece = piece % 97 + 1) {
    const std::size_t n = std::min(piece, 1'000'000 - fed);
    sha.update(std::as_bytes(std::span<const char>(a.data(), n)));
    fed += n;
  }
  EXPECT_EQ(sha.hex_digest(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalUpdatesEqualOneShotAndDigestDoesNotReset) {
  const std::string text(200, 'q');
  Sha256 sha;
  for (std::size_t i = 0; i < text.size(); i += 7) {
    const std::string_view piece = std::string_view(text).substr(i, 7);
    sha.update(std::as_bytes(std::span<const char>(piece.data(), piece.size())));
    EXPECT_EQ(sha.hex_digest(), digest_of(text.substr(0, i + piece.size())));
  }
}

TEST(Sha256, ARestoredStateContinuesTheSameDigest) {
  // Every split point of a 3-block message, through the text form a checkpoint stores.
  const std::string text = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq" + std::string(140, 'z');
  for (std::size_t split = 0; split <= text.size(); split += 13) {
    Sha256 first;
    first.update(std::as_bytes(std::span<const char>(text.data(), split)));
    Sha256 second;
    second.restore(Sha256::from_text(Sha256::to_text(first.state())));
    second.update(std::as_bytes(std::span<const char>(text.data() + split, text.size() - split)));
    EXPECT_EQ(second.hex_digest(), digest_of(text)) << "split at " << split;
  }
}

// "abc" padded by hand to one block (0x80, zeros, the bit length 24 in the last 8 bytes): fed as
// data, it leaves the chaining values equal to the words of SHA-256("abc") and nothing buffered.
std::string padded_abc() {
  std::string block = "abc";
  block.push_back('\x80');
  block.resize(63, '\0');
  block.push_back('\x18');
  return block;
}

TEST(Sha256, TheStateHoldsTheChainingValuesAndTheBytesSinceTheLastBlock) {
  Sha256 fresh;
  fresh.update(std::as_bytes(std::span<const char>("abc", 3)));
  // FIPS 180-4's initial hash value, "abc" buffered: the text an older checkpoint file holds.
  EXPECT_EQ(Sha256::to_text(fresh.state()), "6a09e667 bb67ae85 3c6ef372 a54ff53a 510e527f 9b05688c 1f83d9ab 5be0cd19 3 3 616263");

  const std::string block = padded_abc();
  ASSERT_EQ(block.size(), 64u);
  Sha256 one_block;
  one_block.update(std::as_bytes(std::span<const char>(block.data(), block.size())));
  const Sha256::State s = one_block.state();
  const std::array<std::uint32_t, 8> abc = {0xba7816bf, 0x8f01cfea, 0x414140de, 0x5dae2223,
                                            0xb00361a3, 0x96177a9c, 0xb410ff61, 0xf20015ad};
  EXPECT_EQ(s.h, abc);
  EXPECT_EQ(s.buffered, 0u);
  EXPECT_EQ(s.total_bytes, 64u);
}

TEST(Sha256, AHandMadeStateContinuesAsTheHashOfItsBytes) {
  // IV with "abc" buffered is the state of a hash fed "abc": it ends at SHA-256("abc").
  const Sha256::State abc_state = Sha256::from_text(
      "6a09e667 bb67ae85 3c6ef372 a54ff53a 510e527f 9b05688c 1f83d9ab 5be0cd19 3 3 616263");
  Sha256 abc;
  abc.restore(abc_state);
  EXPECT_EQ(abc.hex_digest(), digest_of("abc"));
  // After the padded block of "abc" the chaining values are SHA-256("abc"): from those, the rest.
  Sha256::State after_block;
  after_block.h = {0xba7816bf, 0x8f01cfea, 0x414140de, 0x5dae2223, 0xb00361a3, 0x96177a9c, 0xb410ff61, 0xf20015ad};
  after_block.total_bytes = 64;
  Sha256 resumed;
  resumed.restore(after_block);
  resumed.update(std::as_bytes(std::span<const char>("xyz", 3)));
  EXPECT_EQ(resumed.hex_digest(), digest_of(padded_abc() + "xyz"));
}

TEST(Sha256, CopiesAreIndependent) {
  Sha256 a;
  a.update(std::as_bytes(std::span<const char>("ab", 2)));
  Sha256 b = a;
  b.update(std::as_bytes(std::span<const char>("c", 1)));
  EXPECT_EQ(a.hex_digest(), digest_of("ab"));
  EXPECT_EQ(b.hex_digest(), digest_of("abc"));
  a = b;
  EXPECT_EQ(a.hex_digest(), digest_of("abc"));
}

TEST(Sha256, AStateNoHashCanBeInIsRefused) {
  Sha256 sha;
  sha.update(std::as_bytes(std::span<const char>("abc", 3)));
  const std::string good = Sha256::to_text(sha.state());
  EXPECT_NO_THROW(Sha256::from_text(good));
  EXPECT_THROW(Sha256::from_text(good.substr(0, good.size() - 2)), std::invalid_argument);  // a byte short
  EXPECT_THROW(Sha256::from_text("6a09e667 bb67ae85"), std::invalid_argument);                // words missing
  Sha256::State bad = sha.state();
  bad.total_bytes = 4;  // 3 buffered bytes cannot be 4 in all
  EXPECT_THROW(sha.restore(bad), std::invalid_argument);
  bad.total_bytes = (std::uint64_t{1} << 61) + 3;  // more bits than SHA-256 can count
  EXPECT_THROW(sha.restore(bad), std::invalid_argument);
  EXPECT_EQ(sha.hex_digest(), digest_of("abc")) << "a refused state leaves the hash as it was";
}

TEST(Sha256, HashesTheRawBytesOfValues) {
  const double x = 0.1;
  Sha256 by_value;
  by_value.update_value(x);
  Sha256 by_bytes;
  by_bytes.update(std::as_bytes(std::span<const double, 1>(&x, 1)));
  EXPECT_EQ(by_value.hex_digest(), by_bytes.hex_digest());
  Sha256 other;
  other.update_value(std::nextafter(x, 1.0));  // one ulp apart: a different digest
  EXPECT_NE(other.hex_digest(), by_value.hex_digest());
}

}  // namespace
}  // namespace qvsim::services
