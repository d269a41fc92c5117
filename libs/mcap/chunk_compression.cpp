#include "mcap/chunk_compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

namespace qvsim::mcap {
namespace {

// Output bytes per input byte no valid stream exceeds (the header says why).
constexpr std::uint64_t kZstdMaxRatio = std::uint64_t{1} << 15;
constexpr std::uint64_t kLz4MaxRatio = 256;
// Frame headers and the like: a tiny chunk may declare a few bytes more than ratio × size.
constexpr std::uint64_t kSlackBytes = 64;
// The zstd window the decoder may allocate: what the declared size needs, but never less than
// 2^24 (the windows zstd's levels 1-19 and other writers use for unknown sizes fit) nor more than
// the library's default limit, 2^27.
constexpr int kMinWindowLog = 24;
constexpr int kMaxWindowLog = 27;
// Where the output buffer starts: enough for the usual ratios of recorded samples, so honest
// chunks are decoded without regrowing.
constexpr std::uint64_t kMinInitialOutput = 64 * 1024;
constexpr std::uint64_t kInitialRatio = 8;

[[noreturn]] void fail(std::uint64_t offset, std::string_view compression, const std::string& why) {
  throw McapError(offset, "chunk compression '" + std::string(compression) + "': " + why);
}

int window_log_for(std::uint64_t size) {
  int log = kMinWindowLog;
  while (log < kMaxWindowLog && (std::uint64_t{1} << log) < size) {
    ++log;
  }
  return log;
}

/// Output that grows with what the decoder produces, never past limit + 1 bytes (so one byte too
/// many is seen as such).
class GrowingOutput final {
 public:
  GrowingOutput(std::uint64_t limit, std::uint64_t stored)
      : limit_(limit),
        bytes_(static_cast<std::size_t>(std::min(limit + 1, std::max(kMinInitialOutput, stored * kInitialRatio)))) {}
  std::uint8_t* free_space() { return bytes_.data() + used_; }
  std::size_t free_bytes() const { return bytes_.size() - used_; }
  void produced(std::size_t n) { used_ += n; }
  std::uint64_t used() const { return used_; }
  bool over_limit() const { return used_ > limit_; }
  /// Makes room for more; false once the buffer already holds limit + 1 bytes.
  bool grow() {
    if (bytes_.size() > limit_) {
      return false;
    }
    bytes_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(limit_ + 1, 2 * std::uint64_t{bytes_.size()})));
    return true;
  }
  Bytes take() && {
    bytes_.resize(used_);
    return std::move(bytes_);
  }

 private:
  std::uint64_t limit_;
  Bytes bytes_;
  std::size_t used_ = 0;
};

Bytes decompress_zstd(std::span<const std::uint8_t> in, std::uint64_t size, std::uint64_t at) {
  const std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!dctx || ZSTD_isError(ZSTD_DCtx_setParameter(dctx.get(), ZSTD_d_windowLogMax, window_log_for(size)))) {
    throw std::runtime_error("zstd: cannot create a decompression context");
  }
  GrowingOutput out(size, in.size());
  ZSTD_inBuffer src{in.data(), in.size(), 0};
  std::size_t pending = 1;  // 0 once a frame is complete
  while (src.pos < src.size || pending != 0) {
    if (out.free_bytes() == 0 && !out.grow()) {
      break;  // over the declared size: reported below
    }
    ZSTD_outBuffer dst{out.free_space(), out.free_bytes(), 0};
    const std::size_t before = src.pos;
    pending = ZSTD_decompressStream(dctx.get(), &dst, &src);
    if (ZSTD_isError(pending)) {
      fail(at, "zstd", std::string("the data does not decode: ") + ZSTD_getErrorName(pending));
    }
    out.produced(dst.pos);
    if (dst.pos == 0 && src.pos == before) {  // room for output, yet no progress: input missing
      fail(at, "zstd", "the data ends inside a frame (truncated)");
    }
  }
  if (out.over_limit()) {
    fail(at, "zstd", "decodes to more than the declared uncompressed_size " + std::to_string(size));
  }
  if (out.used() != size) {
    fail(at, "zstd", "decodes to " + std::to_string(out.used()) + " bytes, not the declared uncompressed_size " +
                         std::to_string(size));
  }
  return std::move(out).take();
}

Bytes decompress_lz4(std::span<const std::uint8_t> in, std::uint64_t size, std::uint64_t at) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) {
    throw std::runtime_error("lz4: cannot create a decompression context");
  }
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> dctx(raw, LZ4F_freeDecompressionContext);
  GrowingOutput out(size, in.size());
  std::size_t pos = 0;
  std::size_t hint = 1;  // 0 once a frame is complete
  while (pos < in.size() || hint != 0) {
    if (out.free_bytes() == 0 && !out.grow()) {
      break;
    }
    std::size_t dst_size = out.free_bytes();
    std::size_t src_size = in.size() - pos;
    hint = LZ4F_decompress(dctx.get(), out.free_space(), &dst_size, in.data() + pos, &src_size, nullptr);
    if (LZ4F_isError(hint)) {
      fail(at, "lz4", std::string("the data is not an LZ4 frame that decodes: ") + LZ4F_getErrorName(hint));
    }
    pos += src_size;
    out.produced(dst_size);
    if (src_size == 0 && dst_size == 0) {  // room for output, yet no progress: input missing
      fail(at, "lz4", "the data ends inside a frame (truncated)");
    }
  }
  if (out.over_limit()) {
    fail(at, "lz4", "decodes to more than the declared uncompressed_size " + std::to_string(size));
  }
  if (out.used() != size) {
    fail(at, "lz4", "decodes to " + std::to_string(out.used()) + " bytes, not the declared uncompressed_size " +
                        std::to_string(size));
  }
  return std::move(out).take();
}

}  // namespace

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::zstd: return "zstd";
    case Compression::lz4: return "lz4";
    case Compression::none: break;
  }
  return "";
}

std::optional<Compression> compression_from_name(std::string_view name) {
  for (Compression c : {Compression::none, Compression::zstd, Compression::lz4}) {
    if (name == compression_name(c)) {
      return c;
    }
  }
  return std::nullopt;
}

std::string_view compression_config_name(Compression c) {
  return c == Compression::none ? "none" : compression_name(c);
}

Bytes compress_records(Compression c, std::span<const std::uint8_t> records) {
  switch (c) {
    case Compression::none:
      return Bytes(records.begin(), records.end());
    case Compression::zstd: {
      Bytes out(ZSTD_compressBound(records.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), records.data(), records.size(), 1);
      if (ZSTD_isError(n)) {
        throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
      }
      out.resize(n);
      return out;
    }
    case Compression::lz4: {
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = records.size();  // lets a reader size its buffer (optional field)
      Bytes out(LZ4F_compressFrameBound(records.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), records.data(), records.size(), &prefs);
      if (LZ4F_isError(n)) {
        throw std::runtime_error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
      }
      out.resize(n);
      return out;
    }
  }
  throw std::invalid_argument("compress_records: unknown compression");
}

Bytes decompress_records(std::string_view compression, std::span<const std::uint8_t> stored,
                         std::uint64_t uncompressed_size, std::uint64_t chunk_offset) {
  const std::optional<Compression> c = compression_from_name(compression);
  if (!c) {
    fail(chunk_offset, compression, "not a compression this reader knows (\"\", zstd, lz4)");
  }
  if (*c == Compression::none) {
    fail(chunk_offset, compression, "decompress_records is for compressed chunks only");
  }
  const std::uint64_t ratio = *c == Compression::zstd ? kZstdMaxRatio : kLz4MaxRatio;
  const std::uint64_t possible = std::min(kMaxChunkUncompressedBytes, stored.size() * ratio + kSlackBytes);
  if (uncompressed_size > possible) {
    fail(chunk_offset, compression,
         "declared uncompressed_size " + std::to_string(uncompressed_size) + " is impossible for " +
             std::to_string(stored.size()) + " stored bytes (at most " + std::to_string(possible) +
             (possible == kMaxChunkUncompressedBytes ? ", this reader's cap on one chunk)" : ")"));
  }
  return *c == Compression::zstd ? decompress_zstd(stored, uncompressed_size, chunk_offset)
                                 : decompress_lz4(stored, uncompressed_size, chunk_offset);
}

}  // namespace qvsim::mcap
