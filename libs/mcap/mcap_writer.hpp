#pragma once
// Crash-safe MCAP writer: one file (or a numbered series when splitting), messages batched into
// chunks (uncompressed, or zstd / lz4 as WriterOptions::compression asks), a full summary on close.
//
// File layout written:
//   magic, Header,
//   Schema / Channel records as they are added, Metadata and Attachment records as they are
//   written (all outside chunks, written to the file at once), then per chunk: Chunk + one
//   Message Index per channel,
//   on close(): DataEnd (CRC of all bytes before it), summary section grouped by opcode (Schema,
//   Channel, Chunk Index, Attachment Index, Metadata Index, Statistics), one Summary Offset per
//   group, Footer (with the summary CRC), magic.
//
// Crash safety. Bytes reach the file only as whole records or whole chunks, each with a single
// write(2), and a Schema or Channel record is written before any chunk that uses it. So after a
// kill -9 at any moment the file is a valid prefix: magic, Header, every record written before,
// every complete chunk; at most the record or chunk being written is cut. McapReader in
// tolerant mode reads such a prefix and recover() turns it into a complete file.
//
// Flush policy. The open chunk lives in memory and goes to the file when it holds
// chunk_size_bytes of records, or when its first message is flush_period old (checked on every
// write_message() and flush_if_due(); call flush_if_due() from a timer when traffic may stop),
// or on flush()/close(). write(2) hands the bytes to the kernel, which survives the death of the
// process; with fsync = true each chunk is also fsync(2)ed (the file's directory once, at
// creation), which survives a power loss. What can be lost is therefore at most the open
// chunk: flush_period of traffic, or chunk_size_bytes, whichever is smaller.
//
// Memory. The open chunk (about chunk_size_bytes, or one message if larger) plus its message
// index (16 bytes per message in it), and when compressing its compressed copy (at most its
// size), is the only thing that grows with traffic. The summary
// bookkeeping grows with the number of chunks only: each closed chunk leaves its encoded Chunk
// Index record, 73 bytes + 10 per channel present in it (1 s chunks of 10 topics for 24 h:
// about 15 MB), plus 16 bytes of Statistics per channel; it is reset with each split file.
// Schemas, channels and metadata records are kept too (to repeat them in every split file).
//
// Splitting. With split_size_bytes or split_duration_ns set, the writer closes the current file
// properly and continues in <stem>_001<ext>, <stem>_002<ext>, ... once the file has grown to
// split_size_bytes (checked after each chunk) or the message about to be written is
// split_duration_ns of log time after the file's first message (split_parts.hpp names the
// files). Every file repeats all schemas, channels and metadata records, so each one is complete
// on its own; an attachment is in the file it was written to only.
//
// Not thread-safe: one thread writes (the recorder serializes its callbacks into it).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mcap/chunk_compression.hpp"
#include "mcap/crc32.hpp"
#include "mcap/mcap_records.hpp"

namespace qvsim::mcap {

struct WriterOptions final {
  std::string profile;                  ///< Header.profile ("" : no registered profile)
  std::string library = "qvsim_mcap";   ///< Header.library
  std::uint64_t chunk_size_bytes = 1024 * 1024;                   ///< size trigger for closing a chunk
  std::chrono::nanoseconds flush_period = std::chrono::seconds(1);  ///< age trigger for closing a chunk
  bool fsync = true;                    ///< fsync(2) every chunk (survive power loss, not only kill -9)
  std::uint64_t split_size_bytes = 0;   ///< 0 = never split by size
  std::uint64_t split_duration_ns = 0;  ///< 0 = never split by log-time span
  /// Each chunk's records compressed when the chunk is closed (chunk_compression.hpp); the
  /// flush triggers and crash safety are the same, chunk_size_bytes counts uncompressed bytes.
  Compression compression = Compression::none;
};

/// Counters since the writer was opened, over all split files.
struct WriterProgress final {
  std::uint64_t messages_written = 0;  ///< accepted by write_message()
  std::uint64_t messages_flushed = 0;  ///< of those, in chunks already handed to the kernel
  std::uint64_t chunks_flushed = 0;
  std::uint64_t buffered_bytes = 0;    ///< the open chunk's size in memory
  std::uint64_t file_bytes = 0;        ///< bytes written to the current file
};

class McapWriter final {
 public:
  /// Creates (truncating) `path` and writes magic and Header to it at once.
  /// Throws std::system_error when the file cannot be created or written.
  explicit McapWriter(std::filesystem::path path, WriterOptions options = {});
  /// Calls close() and swallows its errors: call close() yourself to see them.
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Registers a schema and writes its record; an identical (name, encoding, data) schema
  /// returns the id it already has. Ids count from 1.
  SchemaId add_schema(std::string name, std::string encoding, Bytes data);
  /// add_schema(type_name, "omgidl", idl): `type_name` fully scoped ("qvsim::msg::TruthState"),
  /// `idl` one self-contained IDL text (no #include) defining it and every type it uses.
  SchemaId add_omgidl_schema(std::string type_name, std::string_view idl);

  /// Registers the channel of `topic` and writes its record; ids count from 1. One channel per
  /// topic: the same topic with identical arguments returns the existing id, with different
  /// ones throws std::invalid_argument, as does a schema_id that is neither 0 nor registered.
  ChannelId add_channel(std::string topic, SchemaId schema_id, std::string message_encoding = "cdr",
                        KeyValues metadata = {});
  /// Registers a new channel whatever channels `topic` has already (the spec allows several
  /// channels on one topic, e.g. two publishers; recover() carries a file's channels over one
  /// for one). Throws std::invalid_argument for an unregistered schema_id.
  ChannelId add_further_channel(std::string topic, SchemaId schema_id, std::string message_encoding,
                                KeyValues metadata);

  /// Appends a message to the open chunk; `data` is stored byte for byte. Throws
  /// std::invalid_argument for an unknown channel. May close the chunk (size or age trigger)
  /// and start a new split file.
  void write_message(ChannelId channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);

  /// Writes a Metadata record to the file at once (and to every later split file).
  void write_metadata(std::string name, KeyValues metadata);
  /// Writes an Attachment record (its crc computed here) to the current file at once.
  void write_attachment(Attachment attachment);

  /// Closes the open chunk if its first message is flush_period old.
  void flush_if_due();
  /// Closes the open chunk now (if it holds anything).
  void flush();
  /// Flushes, writes DataEnd, the summary, Footer and magic, and closes the file. Idempotent.
  /// After an I/O error the writer closes without a summary (the file is then a valid prefix
  /// for recover()) and rethrows; later calls throw std::logic_error.
  void close();

  /// Every file written so far, in order (one unless splitting).
  const std::vector<std::filesystem::path>& paths() const { return paths_; }
  WriterProgress progress() const;

 private:
  struct ChunkState final {
    Bytes buffer;  ///< reserved Chunk prefix, then the records
    std::map<ChannelId, std::vector<MessageIndexEntry>> index;
    std::uint64_t start_time_ns = 0;
    std::uint64_t end_time_ns = 0;
    std::uint64_t message_count = 0;
    std::chrono::steady_clock::time_point opened_at;
  };
  struct FileState final {
    int fd = -1;
    std::uint64_t bytes = 0;
    Crc32 data_crc;
    Bytes chunk_index_records;  ///< encoded, for the summary
    std::vector<MetadataIndex> metadata_indexes;
    std::vector<AttachmentIndex> attachment_indexes;
    Statistics statistics;
    std::uint64_t first_log_time_ns = 0;
  };

  void open_file(const std::filesystem::path& path);
  void finish_file();
  void roll_file();
  void write_out(std::span<const std::uint8_t> bytes);
  void write_record_now(const Record& record);
  void reset_chunk();
  void require_open() const;
  [[noreturn]] void fail_io();

  WriterOptions options_;
  std::filesystem::path base_path_;
  std::vector<std::filesystem::path> paths_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<Metadata> metadata_;
  FileState file_;
  ChunkState chunk_;
  Bytes packed_;  ///< a compressed chunk as written (reused: no allocation per chunk)
  bool roll_pending_ = false;
  bool closed_ = false;
  bool failed_ = false;
  std::uint64_t messages_written_ = 0;
  std::uint64_t messages_flushed_ = 0;
  std::uint64_t chunks_flushed_ = 0;
};

}  // namespace qvsim::mcap
