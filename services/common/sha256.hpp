#pragma once
// SHA-256 (FIPS 180-4), incremental, computed by OpenSSL's libcrypto. The dynamics service hashes
// the raw bytes of every tick's truth fields with it (truth_sha256, docs/services.md): two runs are
// bit-identical exactly when their digests agree, whatever the backend or host speed.
//
// The running state can be taken out and put back (state(), restore()), which the dynamics'
// checkpoint needs so that a restarted process continues the same digest. OpenSSL 3.0's EVP
// interface cannot do that (no digest-state export, openssl/openssl#14222), so this uses
// libcrypto's SHA256_Init/Update/Final and the SHA256_CTX fields, deprecated in 3.0 but exported
// (sha256.cpp says how).
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace qvsim::services {

class Sha256 final {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256& other);
  Sha256& operator=(const Sha256& other);  // no moves: a moved-from hash would have no state

  void update(std::span<const std::byte> bytes);
  /// The raw bytes of a trivially copyable value (host byte order: the digest is per platform).
  template <class T>
  void update_value(const T& value) {
    update(std::as_bytes(std::span<const T, 1>(&value, 1)));
  }

  /// The digest of everything so far, as 64 lowercase hex digits. Does not reset the state.
  std::string hex_digest() const;

  /// The running state, to continue the same digest elsewhere (the dynamics' checkpoint): a hash
  /// restored from state() and fed the rest of the input ends at the digest of the whole input.
  /// h are FIPS 180-4's chaining values H0..H7 after the last whole 64-byte block; buffer holds the
  /// `buffered` bytes since then.
  struct State final {
    std::array<std::uint32_t, 8> h{};
    std::array<std::uint8_t, 64> buffer{};
    std::size_t buffered = 0;
    std::uint64_t total_bytes = 0;
  };
  State state() const;
  /// Throws std::invalid_argument for a state no hash can be in (buffered ≥ 64, a byte count that
  /// disagrees with it, or 2^61 bytes or more: SHA-256 counts bits in 64 bits).
  void restore(const State& state);
  /// The state as text ("h0..h7 total_bytes buffered buffer", hex) and back; from_text throws
  /// std::invalid_argument naming what is wrong.
  static std::string to_text(const State& state);
  static State from_text(const std::string& text);

 private:
  struct Context;  // libcrypto's SHA256_CTX (sha256.cpp): no OpenSSL header in this one
  std::unique_ptr<Context> ctx_;
};

}  // namespace qvsim::services
