#pragma once
// Rebuilds a complete MCAP file from a damaged or unfinished one (typically a recording whose
// writer was killed): everything in the input's valid prefix is rewritten through McapWriter
// with a fresh message index, summary and footer.
//
// Kept: schemas, channels, metadata records, and every message that lies in a complete,
// CRC-checked chunk (or outside chunks) before the first unreadable byte, in file order, byte
// for byte, with their sequence numbers and both timestamps. Input chunk boundaries are kept
// (each input chunk becomes one output chunk unless larger than chunk_size_bytes). Ids are
// renumbered from 1 in order of first appearance, which reproduces a qvsim writer's ids.
// Dropped: the cut or corrupt tail, the old index and summary, attachments (qvsim writes none).
#include <cstdint>
#include <filesystem>
#include <optional>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"

namespace qvsim::mcap {

struct RecoverResult final {
  std::uint64_t messages_kept = 0;
  std::uint64_t chunks_kept = 0;    ///< complete input chunks carried over
  std::uint64_t schemas_kept = 0;
  std::uint64_t channels_kept = 0;
  std::uint64_t metadata_kept = 0;
  std::uint64_t bytes_dropped = 0;  ///< input bytes after its valid prefix
  bool input_complete = false;      ///< the input was already a complete, valid file
  std::optional<McapError> stop;    ///< the problem that ended the input's valid prefix
};

/// Writes the recovered file to `output` (created or truncated; must not be `input`).
/// `options` configure the output writer (splitting is ignored). Throws McapError when the
/// input is not an MCAP file at all or defines two different channels on one topic,
/// std::system_error on I/O failure, std::invalid_argument if output is input.
RecoverResult recover(const std::filesystem::path& input, const std::filesystem::path& output,
                      WriterOptions options = {});

}  // namespace qvsim::mcap
