#include "common/sha256.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

// SHA256_Init/Update/Final and the SHA256_CTX fields are deprecated since OpenSSL 3.0 in favour of
// EVP, which cannot take a running digest out or put one back (openssl/openssl#14222); asking for
// the 1.1.1 API declares them without the deprecation attribute (openssl_user_macros(7)). Behind
// them is the code EVP_sha256() runs in the default provider, with its SHA-NI / AVX2 paths.
#define OPENSSL_API_COMPAT 0x10101000L
#include <openssl/sha.h>

namespace qvsim::services {

struct Sha256::Context final {
  SHA256_CTX sha;
};

namespace {

static_assert(sizeof(SHA_LONG) == sizeof(std::uint32_t));
static_assert(sizeof(SHA256_CTX::data) == sizeof(Sha256::State::buffer));

constexpr std::uint64_t kMaxBytes = std::uint64_t{1} << 61;  // SHA-256 counts the message in bits, in 64 bits

void require(int ok, const char* what) {
  if (ok != 1) {
    throw std::runtime_error(std::string("libcrypto ") + what + " failed");
  }
}

}  // namespace

Sha256::Sha256() : ctx_(std::make_unique<Context>()) { require(SHA256_Init(&ctx_->sha), "SHA256_Init"); }

Sha256::~Sha256() = default;

Sha256::Sha256(const Sha256& other) : ctx_(std::make_unique<Context>(*other.ctx_)) {}

Sha256& Sha256::operator=(const Sha256& other) {
  *ctx_ = *other.ctx_;
  return *this;
}

void Sha256::update(std::span<const std::byte> bytes) {
  require(SHA256_Update(&ctx_->sha, bytes.data(), bytes.size()), "SHA256_Update");
}

std::string Sha256::hex_digest() const {
  SHA256_CTX tail = ctx_->sha;  // finishing must not disturb further updates
  std::array<unsigned char, SHA256_DIGEST_LENGTH> digest{};
  require(SHA256_Final(digest.data(), &tail), "SHA256_Final");
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * digest.size());
  for (const unsigned char b : digest) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0xF]);
  }
  return out;
}

Sha256::State Sha256::state() const {
  const SHA256_CTX& c = ctx_->sha;
  State state;
  std::copy(std::begin(c.h), std::end(c.h), state.h.begin());
  const std::uint64_t bits = (std::uint64_t{c.Nh} << 32) | c.Nl;
  state.total_bytes = bits / 8;
  state.buffered = c.num;  // data holds the bytes since the last whole block, as they came
  std::memcpy(state.buffer.data(), c.data, state.buffered);
  return state;
}

void Sha256::restore(const State& state) {
  if (state.buffered >= state.buffer.size() || state.total_bytes % state.buffer.size() != state.buffered ||
      state.total_bytes >= kMaxBytes) {
    throw std::invalid_argument("sha256 state: " + std::to_string(state.buffered) + " buffered bytes of " +
                                std::to_string(state.total_bytes) + " in all cannot be");
  }
  SHA256_CTX c;
  require(SHA256_Init(&c), "SHA256_Init");  // md_len, a zeroed buffer
  std::copy(state.h.begin(), state.h.end(), std::begin(c.h));
  const std::uint64_t bits = state.total_bytes * 8;
  c.Nl = static_cast<SHA_LONG>(bits & 0xFFFFFFFFu);
  c.Nh = static_cast<SHA_LONG>(bits >> 32);
  c.num = static_cast<unsigned int>(state.buffered);
  std::memcpy(c.data, state.buffer.data(), state.buffered);
  ctx_->sha = c;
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
