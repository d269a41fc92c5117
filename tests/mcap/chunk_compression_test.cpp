#include "mcap/chunk_compression.hpp"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>

#include <random>
#include <string>

namespace qvsim::mcap {
namespace {

// Records-like bytes: runs of structure with noise in them, so both codecs find something.
Bytes sample_records(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = i % 16 < 10 ? static_cast<std::uint8_t>(i / 16) : static_cast<std::uint8_t>(rng());
  }
  return b;
}

std::string reason_of(std::string_view compression, const Bytes& stored, std::uint64_t size) {
  try {
    decompress_records(compression, stored, size, 1234);
  } catch (const McapError& e) {
    EXPECT_EQ(e.offset(), 1234u);
    return e.reason();
  }
  return "accepted";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ChunkCompression, NamesAreTheSpecs) {
  EXPECT_EQ(compression_name(Compression::none), "");
  EXPECT_EQ(compression_name(Compression::zstd), "zstd");
  EXPECT_EQ(compression_name(Compression::lz4), "lz4");
  EXPECT_EQ(compression_from_name(""), Compression::none);
  EXPECT_EQ(compression_from_name("lz4"), Compression::lz4);
  EXPECT_FALSE(compression_from_name("none").has_value());  // not a Chunk's spelling
  EXPECT_FALSE(compression_from_name("LZ4").has_value());
  EXPECT_EQ(compression_config_name(Compression::none), "none");
  EXPECT_EQ(compression_config_name(Compression::zstd), "zstd");
}

// What we write is a standard frame: the libraries' own one-shot decoders read it, and the
// frame starts with the format's magic number.
TEST(ChunkCompression, WritesStandardFramesThatRoundTrip) {
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{100}, std::size_t{70'000}, std::size_t{1} << 20}) {
    const Bytes records = sample_records(n, n);
    const Bytes z = compress_records(Compression::zstd, records);
    ASSERT_GE(z.size(), 4u);
    EXPECT_EQ(z[0] | z[1] << 8 | z[2] << 16 | static_cast<std::uint32_t>(z[3]) << 24, 0xFD2FB528u);
    Bytes reference(n + 1);
    EXPECT_EQ(ZSTD_decompress(reference.data(), reference.size(), z.data(), z.size()), n);
    reference.resize(n);
    EXPECT_EQ(reference, records);
    EXPECT_EQ(decompress_records("zstd", z, n, 0), records) << n;

    const Bytes l = compress_records(Compression::lz4, records);
    ASSERT_GE(l.size(), 4u);
    EXPECT_EQ(l[0] | l[1] << 8 | l[2] << 16 | static_cast<std::uint32_t>(l[3]) << 24, 0x184D2204u);
    LZ4F_dctx* dctx = nullptr;
    ASSERT_FALSE(LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION)));
    Bytes lref(n + 1);
    std::size_t out = lref.size();
    std::size_t in = l.size();
    EXPECT_EQ(LZ4F_decompress(dctx, lref.data(), &out, l.data(), &in, nullptr), 0u);  // 0: the frame is complete
    LZ4F_freeDecompressionContext(dctx);
    EXPECT_EQ(in, l.size());
    lref.resize(out);
    EXPECT_EQ(lref, records);
    EXPECT_EQ(decompress_records("lz4", l, n, 0), records) << n;
    if (n >= 70'000) {
      EXPECT_LT(z.size(), n / 2);
      EXPECT_LT(l.size(), n);
    }
  }
}

// Frames as other writers make them: streamed without a content size, with checksums, linked
// lz4 blocks, two zstd frames back to back (a zstd stream may hold several).
TEST(ChunkCompression, ReadsFramesOtherWritersMake) {
  const Bytes records = sample_records(300'000, 7);
  {
    ZSTD_CCtx* cctx = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, 19);
    ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
    Bytes z(ZSTD_compressBound(records.size()) * 2);
    std::size_t total = 0;
    for (std::size_t half = 0; half < 2; ++half) {  // two frames of unknown size (streamed)
      ZSTD_inBuffer in{records.data() + half * records.size() / 2, records.size() / 2, 0};
      ZSTD_outBuffer out{z.data() + total, z.size() - total, 0};
      while (in.pos < in.size) {  // fed before the end is known, as a streaming writer does
        ZSTD_compressStream2(cctx, &out, &in, ZSTD_e_continue);
      }
      ZSTD_inBuffer none{nullptr, 0, 0};
      while (ZSTD_compressStream2(cctx, &out, &none, ZSTD_e_end) != 0) {
      }
      total += out.pos;
    }
    ZSTD_freeCCtx(cctx);
    z.resize(total);
    ASSERT_EQ(ZSTD_getFrameContentSize(z.data(), z.size()), ZSTD_CONTENTSIZE_UNKNOWN);
    EXPECT_EQ(decompress_records("zstd", z, records.size(), 0), records);
  }
  {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.blockMode = LZ4F_blockLinked;
    prefs.frameInfo.blockSizeID = LZ4F_max64KB;
    prefs.frameInfo.contentChecksumFlag = LZ4F_contentChecksumEnabled;
    prefs.frameInfo.blockChecksumFlag = LZ4F_blockChecksumEnabled;
    prefs.compressionLevel = 9;  // lz4hc
    Bytes l(LZ4F_compressFrameBound(records.size(), &prefs));
    l.resize(LZ4F_compressFrame(l.data(), l.size(), records.data(), records.size(), &prefs));
    EXPECT_EQ(decompress_records("lz4", l, records.size(), 0), records);
    Bytes bad = l;
    bad[bad.size() / 2] ^= 0x01;  // the block checksum catches it
    EXPECT_NE(reason_of("lz4", bad, records.size()), "accepted");
  }
}

// The densest streams each format can hold decode: the size bound refuses no valid chunk.
TEST(ChunkCompression, TheDensestValidStreamsAreWithinTheBound) {
  // zstd by hand (RFC 8878): magic, frame header (window 2^17, no content size), 64 RLE blocks
  // of 128 KiB each (3-byte block header: last flag, type 1 = RLE, size; then the byte).
  Bytes z = {0x28, 0xB5, 0x2F, 0xFD, 0x00, (17 - 10) << 3};
  constexpr std::uint32_t kBlock = 128 * 1024;
  for (int i = 0; i < 64; ++i) {
    const std::uint32_t h = (i == 63 ? 1u : 0u) | (1u << 1) | (kBlock << 3);
    z.insert(z.end(), {static_cast<std::uint8_t>(h), static_cast<std::uint8_t>(h >> 8),
                       static_cast<std::uint8_t>(h >> 16), 0x42});
  }
  const std::uint64_t size = std::uint64_t{64} * kBlock;
  EXPECT_GT(size / z.size(), 30'000u);  // close to the 2^15 bound
  const Bytes out = decompress_records("zstd", z, size, 0);
  EXPECT_EQ(out, Bytes(size, 0x42));

  const Bytes zeros(std::size_t{8} << 20, 0);
  const Bytes l = compress_records(Compression::lz4, zeros);
  EXPECT_GT(zeros.size() / l.size(), 200u);  // close to the 256 bound
  EXPECT_EQ(decompress_records("lz4", l, zeros.size(), 0), zeros);
}

TEST(ChunkCompression, RefusesAnImpossibleDeclaredSizeBeforeDecoding) {
  const Bytes records = sample_records(1000, 3);
  const Bytes z = compress_records(Compression::zstd, records);
  const Bytes l = compress_records(Compression::lz4, records);
  // One byte past each format's bound: refused as impossible (not decoded and found short).
  EXPECT_TRUE(contains(reason_of("zstd", z, z.size() * 32768 + 65), "is impossible for " + std::to_string(z.size())));
  EXPECT_TRUE(contains(reason_of("lz4", l, l.size() * 256 + 65), "is impossible for " + std::to_string(l.size())));
  // Past the cap on one chunk, even where the ratio would allow it.
  const Bytes big(40'000, 0);
  EXPECT_TRUE(contains(reason_of("zstd", big, kMaxChunkUncompressedBytes + 1), "this reader's cap on one chunk"));
  EXPECT_TRUE(contains(reason_of("zstd", z, std::uint64_t{1} << 62), "is impossible"));
}

TEST(ChunkCompression, RefusesWhatDoesNotDecodeToTheDeclaredSize) {
  const Bytes records = sample_records(5000, 4);
  for (Compression c : {Compression::zstd, Compression::lz4}) {
    const std::string name(compression_name(c));
    const Bytes packed = compress_records(c, records);
    EXPECT_TRUE(contains(reason_of(name, packed, records.size() - 1), "more than the declared uncompressed_size")) << name;
    EXPECT_TRUE(contains(reason_of(name, packed, records.size() + 1), "not the declared uncompressed_size")) << name;
    const Bytes cut(packed.begin(), packed.end() - 3);
    EXPECT_NE(reason_of(name, cut, records.size()), "accepted") << name;
    Bytes extra = packed;
    extra.push_back(0x00);  // a stray byte after the frame
    EXPECT_NE(reason_of(name, extra, records.size()), "accepted") << name;
    EXPECT_NE(reason_of(name, Bytes{}, 0), "accepted") << name;  // no frame at all
    EXPECT_NE(reason_of(name, Bytes(64, 0xEE), 100), "accepted") << name;
  }
  EXPECT_TRUE(contains(reason_of("brotli", records, records.size()), "'brotli': not a compression this reader knows"));
  EXPECT_TRUE(contains(reason_of("", records, records.size()), "for compressed chunks only"));
}

// A zstd frame that asks for a window far beyond what its declared size needs is refused
// rather than allocated (window log 31: 2 GiB).
TEST(ChunkCompression, RefusesAHugeZstdWindow) {
  Bytes z = {0x28, 0xB5, 0x2F, 0xFD, 0x00, (31 - 10) << 3};
  const std::uint32_t h = 1u | (1u << 1) | (16u << 3);  // one last RLE block of 16 bytes
  z.insert(z.end(), {static_cast<std::uint8_t>(h), static_cast<std::uint8_t>(h >> 8), static_cast<std::uint8_t>(h >> 16),
                     0x42});
  EXPECT_TRUE(contains(reason_of("zstd", z, 16), "does not decode"));
  z[5] = (20 - 10) << 3;  // a sane window: accepted
  EXPECT_EQ(decompress_records("zstd", z, 16, 0), Bytes(16, 0x42));
}

}  // namespace
}  // namespace qvsim::mcap
