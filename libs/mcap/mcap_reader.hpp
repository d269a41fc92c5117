#pragma once
// MCAP reader: a validating linear scan of every record (works on any prefix of a file, e.g. one
// cut short by a crash), and random access through the summary of a properly closed file.
//
// What the linear scan checks, each failure an McapError with the file offset and the reason:
//   structure  magic, Header first, data section up to DataEnd, summary section, Footer, magic,
//              nothing after it; only the records the spec allows in each section (inside a chunk:
//              Schema, Channel, Message); records of opcodes the reader does not know (0x10-0x7F,
//              which a later version of the spec may define, and the application range
//              0x80-0xFF) are skipped wherever they are, as the spec asks, and counted;
//   lengths    every record, string, map and array length against the bytes really present, so a
//              hostile length can neither overrun a buffer nor make the reader allocate more than
//              the file's size;
//   checksums  chunk CRC (of the uncompressed records), attachment CRC, data section CRC (in
//              DataEnd), summary CRC (in Footer), when nonzero;
//   chunks     compression "", "zstd" or "lz4" (chunk_compression.hpp: the declared uncompressed
//              size is bounded before anything is allocated, and must be what the data decodes to);
//   meaning    a Channel's schema and a Message's channel defined earlier in the file, ids never
//              redefined differently, message log times inside their chunk's time range.
// A chunk is all or nothing: its inner records are returned only after the whole chunk has been
// read and checked.
//
// ReadMode::strict throws at the first problem, including a file that simply ends before its
// Footer. ReadMode::tolerant instead ends the scan there and reports it in status(): every record
// returned lies in the valid prefix [0, valid_bytes), and unreadable_bytes() are after it. Only a
// file that does not start with (a prefix of) the MCAP magic is rejected in both modes.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <vector>

#include "mcap/crc32.hpp"
#include "mcap/mcap_records.hpp"

namespace qvsim::mcap {

enum class ReadMode { strict, tolerant };

/// One record of the linear scan.
struct RecordAt final {
  /// File offset of the record's opcode byte; in a compressed chunk, where a record has no bytes
  /// of its own in the file, the offset of its Chunk record.
  std::uint64_t offset = 0;
  std::uint64_t length = 0;  ///< whole record, prefix included
  bool in_chunk = false;     ///< unpacked from the Chunk returned just before it
  bool compressed = false;   ///< in_chunk, and that chunk is compressed (offset is the Chunk's)
  Record record;
};

/// Where the linear scan ended; final once next() has returned nullopt.
struct ScanStatus final {
  bool complete = false;          ///< read through Footer and trailing magic without a problem
  std::uint64_t file_size = 0;
  std::uint64_t valid_bytes = 0;  ///< end of the last complete top-level record (or chunk)
  std::optional<McapError> stop;  ///< tolerant mode: the problem that ended the scan early
  /// Records of unknown opcodes returned so far (as OpaqueRecord), by opcode, in and outside chunks.
  std::map<std::uint8_t, std::uint64_t> skipped_records;
  std::uint64_t unreadable_bytes() const { return file_size - valid_bytes; }
};

/// The summary section of a closed file.
struct Summary final {
  Footer footer;
  std::map<SchemaId, Schema> schemas;
  std::map<ChannelId, Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<AttachmentIndex> attachment_indexes;
  std::optional<Statistics> statistics;
  std::vector<SummaryOffset> summary_offsets;
};

class McapReader final {
 public:
  /// Opens `path`; throws std::system_error if it cannot be opened, McapError if it does not
  /// start with the MCAP magic (or, shorter than the magic, with a prefix of it).
  explicit McapReader(const std::filesystem::path& path, ReadMode mode = ReadMode::strict);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  /// The next record in file order, the records of a chunk right after the chunk; nullopt at the
  /// end (tolerant mode: also where the scan stopped).
  std::optional<RecordAt> next();
  const ScanStatus& status() const { return status_; }
  std::uint64_t file_size() const { return status_.file_size; }

  /// Reads the summary through the Footer at the end of the file. nullopt if the file has no
  /// trailing Footer and magic (unfinished, e.g. after a crash) or a Footer without summary.
  /// Throws McapError when the summary is there but damaged (CRC, lengths, records).
  std::optional<Summary> read_summary() const;
  /// The messages of the chunk a Chunk Index points to, checked (record type, length, CRC).
  std::vector<Message> read_chunk_messages(const ChunkIndex& index) const;
  /// The Metadata record a Metadata Index points to.
  Metadata read_metadata(const MetadataIndex& index) const;

 private:
  enum class Section { magic, header, data, summary, end };

  std::optional<RecordAt> scan();
  RecordAt step();
  void check(RecordAt& r);
  void check_footer(const Footer& footer, std::span<const std::uint8_t> prefix, std::span<const std::uint8_t> content);
  void unpack_chunk(const Chunk& chunk, std::uint64_t chunk_offset);
  Bytes read_at(std::uint64_t offset, std::uint64_t n) const;

  int fd_ = -1;
  ReadMode mode_;
  ScanStatus status_;
  Section section_ = Section::magic;
  std::uint64_t pos_ = 0;
  std::uint64_t summary_start_ = 0;
  Crc32 data_crc_;
  Crc32 summary_crc_;
  std::map<SchemaId, Schema> schemas_;
  std::map<ChannelId, Channel> channels_;
  std::deque<RecordAt> pending_;
  bool done_ = false;
};

/// Everything a linear scan of `path` yields, gathered (tests, small files, tools).
struct FileContents final {
  std::optional<Header> header;
  std::map<SchemaId, Schema> schemas;
  std::map<ChannelId, Channel> channels;
  std::vector<Message> messages;  ///< file order
  std::vector<Metadata> metadata;
  std::vector<Attachment> attachments;  ///< file order
  std::optional<Statistics> statistics;  ///< from the summary section, if there is one
  std::uint64_t chunk_count = 0;
  ScanStatus status;
};
FileContents read_file(const std::filesystem::path& path, ReadMode mode = ReadMode::strict);
/// What read_file() gathers of one record (Header, Schema, Channel, Message, Metadata,
/// Attachment, Statistics, Chunk; the rest is left out).
void gather(FileContents& out, Record&& record);

}  // namespace qvsim::mcap
