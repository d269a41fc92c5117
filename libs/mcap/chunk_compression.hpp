#pragma once
// Chunk compression as the MCAP spec lists it ("Supported compression formats"): a Chunk's
// `compression` string is "" (none), "zstd" (one or more Zstandard frames, RFC 8878) or "lz4"
// (one LZ4 *frame*, the lz4 frame format with its magic 0x184D2204, not a raw LZ4 block) —
// what Foxglove's reference readers decode with ZSTD_decompress and LZ4F_decompress. Debian's
// libzstd and liblz4 do the work.
//
// Decompression trusts nothing in the file. Before anything is allocated, the declared
// uncompressed size must be one the format can produce from the bytes present at all:
//   zstd  at most 2^15 bytes per compressed byte: the densest zstd block is an RLE block, 4 bytes
//         (3-byte header, the repeated byte) for at most 128 KiB (Block_Maximum_Size);
//   lz4   at most 256 bytes per compressed byte: a match's length grows by at most 255 per byte
//         of its length field;
// and at most kMaxChunkUncompressedBytes (1 GiB) in any case. A larger chunk would be a single
// message of over a gigabyte, which no recorder of this kind writes, and the reader holds a chunk
// up to three times (stored, uncompressed, decoded messages). Even within those bounds the output
// buffer grows only as the decoder really produces bytes, and the zstd window the decoder may
// allocate is capped to what the declared size needs (at least 16 MiB, which every zstd level
// below --long fits): a few hostile bytes cannot make the reader allocate a gigabyte.
// Afterwards the output must be exactly the declared size, every input byte must have been
// consumed, and the chunk's uncompressed CRC (when nonzero) is checked by the caller.
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "mcap/mcap_records.hpp"

namespace qvsim::mcap {

enum class Compression : std::uint8_t { none, zstd, lz4 };

inline constexpr std::uint64_t kMaxChunkUncompressedBytes = std::uint64_t{1} << 30;

/// "" for none, "zstd", "lz4": the Chunk record's compression string.
std::string_view compression_name(Compression c);
/// The inverse of compression_name; nullopt for any other string.
std::optional<Compression> compression_from_name(std::string_view name);
/// "none", "zstd", "lz4": compression_name with "none" spelled out (tables, test names).
std::string_view compression_config_name(Compression c);

/// The chunk records compressed (zstd level 1, lz4 frame at its default fast level); a copy for
/// none. Throws std::runtime_error if the library fails (out of memory).
Bytes compress_records(Compression c, std::span<const std::uint8_t> records);

/// The uncompressed records of a compressed chunk (compression "zstd" or "lz4") whose records
/// field holds `stored`, declared to be `uncompressed_size` bytes. Throws McapError at
/// `chunk_offset` for "" or an unknown compression, an impossible size (see above), data the
/// decoder refuses, or output of another size than declared.
Bytes decompress_records(std::string_view compression, std::span<const std::uint8_t> stored,
                         std::uint64_t uncompressed_size, std::uint64_t chunk_offset);

}  // namespace qvsim::mcap
