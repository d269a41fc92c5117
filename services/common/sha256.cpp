#include "common/sha256.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>

namespace qvsim::services {
namespace {

constexpr std::array<std::uint32_t, 64> kRound = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
    0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
    0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
    0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
    0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
    0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
    0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
    0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

constexpr std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

}  // namespace

Sha256::Sha256() : h_{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19} {}

void Sha256::compress(const std::uint8_t* block) {
  std::array<std::uint32_t, 64> w{};
  for (int i = 0; i < 16; ++i) {
    w[i] = (std::uint32_t{block[4 * i]} << 24) | (std::uint32_t{block[4 * i + 1]} << 16) |
           (std::uint32_t{block[4 * i + 2]} << 8) | std::uint32_t{block[4 * i + 3]};
  }
  for (int i = 16; i < 64; ++i) {
    const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
    const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
    w[i] = w[i - 16] + s0 + w[i - 7] + s1;
  }
  std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
  for (int i = 0; i < 64; ++i) {
    const std::uint32_t s1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
    const std::uint32_t ch = (e & f) ^ (~e & g);
    const std::uint32_t t1 = h + s1 + ch + kRound[i] + w[i];
    const std::uint32_t s0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
    const std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
    const std::uint32_t t2 = s0 + maj;
    h = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h_[0] += a;
  h_[1] += b;
  h_[2] += c;
  h_[3] += d;
  h_[4] += e;
  h_[5] += f;
  h_[6] += g;
  h_[7] += h;
}

void Sha256::update(std::span<const std::byte> bytes) {
  total_bytes_ += bytes.size();
  for (const std::byte b : bytes) {
    buffer_[buffered_++] = static_cast<std::uint8_t>(b);
    if (buffered_ == buffer_.size()) {
      compress(buffer_.data());
      buffered_ = 0;
    }
  }
}

std::string Sha256::hex_digest() const {
  Sha256 tail = *this;  // padding must not disturb further updates
  const std::uint64_t bit_length = total_bytes_ * 8;
  const std::byte one{0x80};
  const std::byte zero{0x00};
  tail.update(std::span<const std::byte>(&one, 1));
  while (tail.buffered_ != 56) {
    tail.update(std::span<const std::byte>(&zero, 1));
  }
  for (int i = 7; i >= 0; --i) {
    const std::byte b{static_cast<std::uint8_t>(bit_length >> (8 * i))};
    tail.update(std::span<const std::byte>(&b, 1));
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(64);
  for (const std::uint32_t word : tail.h_) {
    for (int shift = 28; shift >= 0; shift -= 4) {
      out.push_back(kHex[(word >> shift) & 0xF]);
    }
  }
  return out;
}

void Sha256::restore(const State& state) {
  if (state.buffered >= state.buffer.size() || state.total_bytes % state.buffer.size() != state.buffered) {
    throw std::invalid_argument("sha256 state: " + std::to_string(state.buffered) + " buffered bytes of " +
                                std::to_string(state.total_bytes) + " in all cannot be");
  }
  h_ = state.h;
  buffer_ = state.buffer;
  buffered_ = state.buffered;
  total_bytes_ = state.total_bytes;
}

std::string Sha256::to_text(const State& state) {
  std::string out;
  char word[24];
  for (const std::uint32_t h : state.h) {
    std::snprintf(word, sizeof word, "%08x ", h);
    out += word;
  }
  std::snprintf(word, sizeof word, "%llx %zx ", static_cast<unsigned long long>(state.total_bytes), state.buffered);
  out += word;
  for (std::size_t i = 0; i < state.buffered; ++i) {
    std::snprintf(word, sizeof word, "%02x", state.buffer[i]);
    out += word;
  }
  return out;
}

Sha256::State Sha256::from_text(const std::string& text) {
  std::istringstream in(text);
  State state;
  in >> std::hex;
  for (std::uint32_t& h : state.h) {
    if (!(in >> h)) {
      throw std::invalid_argument("sha256 state: cannot read '" + text + "'");
    }
  }
  if (!(in >> state.total_bytes >> state.buffered)) {
    throw std::invalid_argument("sha256 state: cannot read '" + text + "'");
  }
  std::string bytes;
  in >> bytes;  // absent when nothing is buffered
  if (state.buffered >= state.buffer.size() || bytes.size() != 2 * state.buffered) {
    throw std::invalid_argument("sha256 state: " + std::to_string(bytes.size() / 2) + " buffered bytes given, " +
                                std::to_string(state.buffered) + " declared");
  }
  for (std::size_t i = 0; i < state.buffered; ++i) {
    state.buffer[i] = static_cast<std::uint8_t>(std::stoul(bytes.substr(2 * i, 2), nullptr, 16));
  }
  Sha256 check;
  check.restore(state);  // the same consistency rules
  return state;
}

}  // namespace qvsim::services
