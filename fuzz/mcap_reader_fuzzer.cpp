// libFuzzer target: bytes → McapReader, both modes, then random access through the summary.
// Besides "no crash, no hang, no sanitizer report, no exception but McapError" (with libFuzzer's
// -malloc_limit_mb catching any allocation the file's few bytes cannot justify), it checks what
// mcap_reader.hpp promises:
//   * only an input that does not start with (a prefix of) the magic is refused outright;
//   * tolerant mode returns records inside [0, valid_bytes) ⊆ the file (those of a compressed
//     chunk at their Chunk's offset), and ends either complete or with the reason it stopped;
//   * strict mode succeeds exactly when tolerant mode is complete, with the same records, and
//     otherwise fails with the error tolerant mode stopped at.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "mcap/mcap_reader.hpp"
#include "mem_file.hpp"

namespace {

using qvsim::mcap::McapError;
using qvsim::mcap::McapReader;
using qvsim::mcap::ReadMode;
using qvsim::mcap::RecordAt;

void require(bool holds, const char* what) {
  if (!holds) {
    std::fprintf(stderr, "mcap reader contract: %s\n", what);
    std::abort();
  }
}

struct Seen final {
  std::uint64_t offset;
  std::uint64_t length;
  bool in_chunk;
  bool compressed;
  std::uint8_t opcode;
  bool operator==(const Seen&) const = default;
};

std::vector<Seen> scan(McapReader& reader) {
  std::vector<Seen> seen;
  while (std::optional<RecordAt> r = reader.next()) {
    seen.push_back({r->offset, r->length, r->in_chunk, r->compressed, qvsim::mcap::opcode_of(r->record)});
  }
  return seen;
}

void random_access(const McapReader& reader) {
  try {
    const std::optional<qvsim::mcap::Summary> summary = reader.read_summary();
    if (!summary) {
      return;
    }
    for (const qvsim::mcap::ChunkIndex& ci : summary->chunk_indexes) {
      try {
        reader.read_chunk_messages(ci);
      } catch (const McapError&) {
      }
    }
    for (const qvsim::mcap::MetadataIndex& mi : summary->metadata_indexes) {
      try {
        reader.read_metadata(mi);
      } catch (const McapError&) {
      }
    }
  } catch (const McapError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static qvsim::fuzz::MemFile file("mcap_reader_fuzz");
  file.assign({data, size});
  const std::size_t n = std::min(size, qvsim::mcap::kMagic.size());
  const bool magic_prefix = std::equal(data, data + n, qvsim::mcap::kMagic.begin());

  std::optional<McapReader> tolerant;
  try {
    tolerant.emplace(file.path(), ReadMode::tolerant);
  } catch (const McapError&) {
    require(!magic_prefix, "a file starting with the magic refused outright");
    return 0;
  }
  require(magic_prefix, "a file without the magic accepted");
  const std::vector<Seen> records = scan(*tolerant);
  const qvsim::mcap::ScanStatus status = tolerant->status();
  require(status.file_size == size, "file_size is not the input's size");
  require(status.valid_bytes <= status.file_size, "valid_bytes beyond the file");
  require(status.complete != status.stop.has_value(), "tolerant scan neither complete nor stopped with a reason");
  require(!status.complete || status.valid_bytes == size, "a complete scan with unreadable bytes");
  for (const Seen& r : records) {
    // A compressed chunk's records have no bytes in the file: they carry their Chunk's offset.
    require(r.compressed ? r.in_chunk && r.offset < status.valid_bytes : r.offset + r.length <= status.valid_bytes,
            "a record returned beyond the valid prefix");
  }
  random_access(*tolerant);

  McapReader strict(file.path(), ReadMode::strict);
  std::vector<Seen> strict_records;
  try {
    strict_records = scan(strict);
    require(status.complete, "strict scan succeeded where tolerant scan stopped");
    require(strict_records == records, "strict and tolerant scans returned different records");
  } catch (const McapError& e) {
    require(!status.complete, "strict scan failed where tolerant scan completed");
    require(e.offset() == status.stop->offset() && e.reason() == status.stop->reason(),
            "strict scan failed with another error than tolerant scan stopped at");
  }
  return 0;
}
