#pragma once
// SHA-256 (FIPS 180-4), incremental. The dynamics service hashes the raw bytes of every tick's
// truth fields with it (truth_sha256, docs/services.md): two runs are bit-identical exactly when
// their digests agree, whatever the backend or host speed. Self-contained so that the check
// needs no crypto library.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace qvsim::services {

class Sha256 final {
 public:
  Sha256();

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
  struct State final {
    std::array<std::uint32_t, 8> h{};
    std::array<std::uint8_t, 64> buffer{};
    std::size_t buffered = 0;
    std::uint64_t total_bytes = 0;
  };
  State state() const { return {h_, buffer_, buffered_, total_bytes_}; }
  /// Throws std::invalid_argument for a state no hash can be in (buffered ≥ 64, or a byte count
  /// that disagrees with it).
  void restore(const State& state);
  /// The state as text ("h0..h7 total_bytes buffered buffer", hex) and back; from_text throws
  /// std::invalid_argument naming what is wrong.
  static std::string to_text(const State& state);
  static State from_text(const std::string& text);

 private:
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

}  // namespace qvsim::services
