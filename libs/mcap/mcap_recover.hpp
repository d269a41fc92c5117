#pragma once
// Rebuilds a complete MCAP file from a damaged or unfinished one (typically a recording whose
// writer was killed): everything in the input's valid prefix is rewritten through McapWriter
// with a fresh message index, summary and footer.
//
// Kept: schemas, channels (each input channel one output channel, also several on one topic),
// metadata and attachment records, and every message that lies in a complete, CRC-checked chunk
// (or outside chunks) before the first unreadable byte, in file order, byte for byte, with their
// sequence numbers and both timestamps. Input chunk boundaries are kept (each input chunk
// becomes one output chunk unless larger than chunk_size_bytes). Ids are renumbered from 1 in
// order of first appearance, which reproduces a qvsim writer's ids. The output's chunks are
// compressed as WriterOptions::compression says, whatever the input's were.
// Rebuilt, not carried over: the message indexes, the summary and the footer.
// Dropped, and counted: the cut or corrupt tail (bytes_dropped) and records of opcodes the
// reader does not know (records_dropped: an application's private records mean something only
// to it, and their place among the rebuilt records is not theirs any more).
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"

namespace qvsim::mcap {

struct RecoverResult final {
  std::uint64_t messages_kept = 0;
  std::uint64_t chunks_kept = 0;    ///< complete input chunks carried over
  std::uint64_t schemas_kept = 0;
  std::uint64_t channels_kept = 0;
  std::uint64_t metadata_kept = 0;
  std::uint64_t attachments_kept = 0;
  std::map<std::string, std::uint64_t> input_chunks;  ///< kept input chunks by compression ("" none)
  Compression output_compression = Compression::none;
  std::uint64_t bytes_dropped = 0;  ///< input bytes after its valid prefix
  std::map<std::uint8_t, std::uint64_t> records_dropped;  ///< unknown-opcode records, by opcode
  bool input_complete = false;      ///< the input was already a complete, valid file
  std::optional<McapError> stop;    ///< the problem that ended the input's valid prefix
  /// Nothing of the input was lost: every byte lay in a complete record and every record was
  /// kept (an input cut exactly after a record loses only its index and summary, rebuilt here).
  bool kept_everything() const { return bytes_dropped == 0 && records_dropped.empty(); }
};

/// Writes the recovered file to `output` (created or truncated; must not be `input`).
/// `options` configure the output writer (splitting is ignored). Throws McapError when the
/// input is not an MCAP file at all, std::system_error on I/O failure, std::invalid_argument
/// if output is input.
RecoverResult recover(const std::filesystem::path& input, const std::filesystem::path& output,
                      WriterOptions options = {});

}  // namespace qvsim::mcap
