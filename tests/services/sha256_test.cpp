// SHA-256 against the FIPS 180-2 example digests, and incremental = one-shot.
#include "common/sha256.hpp"

#include <cmath>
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
