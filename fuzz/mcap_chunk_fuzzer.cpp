// libFuzzer target: bytes → a compressed chunk's records (mcap/chunk_compression.hpp), both codecs.
// Input: byte 0 picks the compression name (even: zstd, odd: lz4; 0xFF: an unknown one), bytes
// 1-8 the declared uncompressed size (little-endian), the rest the stored records field. Besides
// "no crash, hang, sanitizer report, or exception but McapError", it checks what the header
// promises:
//   * a declared size beyond the format's bound (2^15 per stored byte for zstd, 256 for lz4, +64;
//     at most 1 GiB) is refused, before anything is decoded or allocated (-malloc_limit_mb);
//   * otherwise the result is exactly the declared size, or an McapError at the chunk's offset;
//   * the writer's compression of the stored bytes decodes back to them.
// Declared sizes between 32 MiB and the bound are not decoded: a valid stream may really produce
// that much, which the fuzzer's 64 MB allocation limit would take for a finding.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "mcap/chunk_compression.hpp"

namespace {

using namespace qvsim::mcap;

void require(bool holds, const char* what) {
  if (!holds) {
    std::fprintf(stderr, "chunk compression contract: %s\n", what);
    std::abort();
  }
}

constexpr std::uint64_t kChunkOffset = 4242;
constexpr std::uint64_t kMaxDecoded = std::uint64_t{32} << 20;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 9) {
    return 0;
  }
  const Compression c = data[0] % 2 == 0 ? Compression::zstd : Compression::lz4;
  const std::string name = data[0] == 0xFF ? std::string("zst") : std::string(compression_name(c));
  std::uint64_t declared = 0;
  for (int i = 0; i < 8; ++i) {
    declared |= std::uint64_t{data[1 + i]} << (8 * i);
  }
  const std::span<const std::uint8_t> stored(data + 9, size - 9);
  const std::uint64_t ratio = c == Compression::zstd ? std::uint64_t{1} << 15 : 256;
  const std::uint64_t bound = std::min(kMaxChunkUncompressedBytes, stored.size() * ratio + 64);

  if (declared <= kMaxDecoded || declared > bound || data[0] == 0xFF) {
    try {
      const Bytes out = decompress_records(name, stored, declared, kChunkOffset);
      require(data[0] != 0xFF, "an unknown compression was decoded");
      require(declared <= bound, "a size beyond the format's bound was accepted");
      require(out.size() == declared, "decoded to another size than declared");
    } catch (const McapError& e) {
      require(e.offset() == kChunkOffset, "an error placed elsewhere than at the chunk");
    }
  }

  const Bytes packed = compress_records(c, stored);
  Bytes back;
  try {
    back = decompress_records(compression_name(c), packed, stored.size(), kChunkOffset);
  } catch (const McapError&) {
    require(false, "what the writer compressed does not decode");
  }
  require(std::equal(back.begin(), back.end(), stored.begin(), stored.end()), "the round trip changed the records");
  return 0;
}
