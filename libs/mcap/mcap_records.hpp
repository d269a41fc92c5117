#pragma once
// MCAP records (format version 0, https://mcap.dev/spec), their opcodes, and their byte encoding.
//
// A file is  <magic><Header><data section>[<summary section>][<summary offset section>]<Footer><magic>
// and every section is a run of records  <opcode: uint8><content length: uint64><content>.
// All integers are little-endian; a String is <uint32 byte length><UTF-8 bytes>; a Map or Array is
// <uint32 byte length of its entries><entries>. Timestamps are uint64 nanoseconds (qvsim: since the
// Unix epoch, UTC). Records may grow new trailing fields, so decoders ignore bytes after the
// fields they know (Message and Footer excepted: a Message's data runs to the end of the record).
#include <array>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace qvsim::mcap {

using Bytes = std::vector<std::uint8_t>;
using SchemaId = std::uint16_t;
using ChannelId = std::uint16_t;
/// Sorted, so a record's encoding does not depend on insertion order.
using KeyValues = std::map<std::string, std::string>;

/// First and last eight bytes of every MCAP file; '0' is the major version.
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
/// Opcode byte plus uint64 content length in front of every record.
inline constexpr std::uint64_t kRecordPrefixBytes = 9;

enum class Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

struct Header final {
  std::string profile;  ///< "" here: qvsim follows no registered profile (ros1/ros2)
  std::string library;  ///< free-form writer name and version
  bool operator==(const Header&) const = default;
};

struct Footer final {
  std::uint64_t summary_start = 0;         ///< file offset of the first summary record, 0 = none
  std::uint64_t summary_offset_start = 0;  ///< file offset of the first Summary Offset record, 0 = none
  /// CRC-32 from summary_start through this record's summary_offset_start field; 0 = not computed
  std::uint32_t summary_crc = 0;
  bool operator==(const Footer&) const = default;
};

struct Schema final {
  SchemaId id = 0;       ///< never 0 (0 means "no schema" in a Channel)
  std::string name;      ///< omgidl: the fully scoped type name, e.g. "qvsim::msg::TruthState"
  std::string encoding;  ///< "omgidl" for qvsim topics
  Bytes data;            ///< omgidl: one self-contained IDL text (no #include), all referenced types in it
  bool operator==(const Schema&) const = default;
};

struct Channel final {
  ChannelId id = 0;
  SchemaId schema_id = 0;        ///< 0 = no schema
  std::string topic;
  std::string message_encoding;  ///< "cdr" for qvsim topics
  KeyValues metadata;
  bool operator==(const Channel&) const = default;
};

struct Message final {
  ChannelId channel_id = 0;
  std::uint32_t sequence = 0;         ///< publisher's counter (wraps at 2^32)
  std::uint64_t log_time_ns = 0;      ///< when the recorder received it
  std::uint64_t publish_time_ns = 0;  ///< when it was published (log time if unknown)
  Bytes data;                         ///< the serialized sample, untouched
  bool operator==(const Message&) const = default;
};

/// A batch of Schema, Channel and Message records. With compression "" `records` is the raw
/// record run and uncompressed_size == records.size(); with "zstd" or "lz4" it is that run
/// compressed (chunk_compression.hpp), and uncompressed_size and the CRC are the run's.
struct Chunk final {
  std::uint64_t message_start_time_ns = 0;  ///< earliest log time inside, 0 if no messages
  std::uint64_t message_end_time_ns = 0;    ///< latest log time inside, 0 if no messages
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;       ///< CRC-32 of the uncompressed records, 0 = not computed
  std::string compression;
  Bytes records;
  bool operator==(const Chunk&) const = default;
};

struct MessageIndexEntry final {
  std::uint64_t log_time_ns = 0;
  std::uint64_t offset = 0;  ///< of the Message record from the start of the chunk's uncompressed records
  bool operator==(const MessageIndexEntry&) const = default;
};

/// Written right after a chunk, one per channel with messages in that chunk.
struct MessageIndex final {
  ChannelId channel_id = 0;
  std::vector<MessageIndexEntry> records;
  bool operator==(const MessageIndex&) const = default;
};

struct ChunkIndex final {
  std::uint64_t message_start_time_ns = 0;
  std::uint64_t message_end_time_ns = 0;
  std::uint64_t chunk_start_offset = 0;  ///< file offset of the Chunk record
  std::uint64_t chunk_length = 0;        ///< whole Chunk record, prefix included
  std::map<ChannelId, std::uint64_t> message_index_offsets;  ///< channel -> file offset of its Message Index
  std::uint64_t message_index_length = 0;  ///< all Message Index records after the chunk, prefixes included
  std::string compression;
  std::uint64_t compressed_size = 0;    ///< size of the Chunk's records field as stored
  std::uint64_t uncompressed_size = 0;
  bool operator==(const ChunkIndex&) const = default;
};

struct Statistics final {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time_ns = 0;  ///< earliest log time in the file, 0 if no messages
  std::uint64_t message_end_time_ns = 0;    ///< latest log time in the file, 0 if no messages
  std::map<ChannelId, std::uint64_t> channel_message_counts;
  bool operator==(const Statistics&) const = default;
};

/// Free-form named key/value record (qvsim: the scenario text, software versions, ...).
struct Metadata final {
  std::string name;
  KeyValues metadata;
  bool operator==(const Metadata&) const = default;
};

struct MetadataIndex final {
  std::uint64_t offset = 0;  ///< file offset of the Metadata record
  std::uint64_t length = 0;  ///< whole record, prefix included
  std::string name;
  bool operator==(const MetadataIndex&) const = default;
};

/// Locates one group of same-opcode records in the summary section.
struct SummaryOffset final {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;   ///< file offset of the group's first record
  std::uint64_t group_length = 0;  ///< bytes of the whole group
  bool operator==(const SummaryOffset&) const = default;
};

/// Last record of the data section.
struct DataEnd final {
  std::uint32_t data_section_crc = 0;  ///< CRC-32 of every file byte before this record; 0 = not computed
  bool operator==(const DataEnd&) const = default;
};

/// A file attached to the recording (outside chunks; qvsim writes none itself, other tools do).
struct Attachment final {
  std::uint64_t log_time_ns = 0;
  std::uint64_t create_time_ns = 0;
  std::string name;
  std::string media_type;
  Bytes data;
  /// CRC-32 of every field before it as encoded; 0 = not computed. append_record() writes the
  /// value given here (McapWriter::write_attachment computes it).
  std::uint32_t crc = 0;
  bool operator==(const Attachment&) const = default;
};

/// Locates one Attachment record (summary section).
struct AttachmentIndex final {
  std::uint64_t offset = 0;  ///< file offset of the Attachment record
  std::uint64_t length = 0;  ///< whole record, prefix included
  std::uint64_t log_time_ns = 0;
  std::uint64_t create_time_ns = 0;
  std::uint64_t data_size = 0;
  std::string name;
  std::string media_type;
  bool operator==(const AttachmentIndex&) const = default;
};

/// A record this library carries without interpreting: an opcode it does not know. The spec
/// reserves 0x01-0x7F for the format (a later version may add records there) and leaves
/// 0x80-0xFF to applications; readers skip what they do not know.
struct OpaqueRecord final {
  std::uint8_t opcode = 0;
  Bytes content;
  bool operator==(const OpaqueRecord&) const = default;
};

using Record = std::variant<Header, Footer, Schema, Channel, Message, Chunk, MessageIndex, ChunkIndex, Attachment,
                            AttachmentIndex, Statistics, Metadata, MetadataIndex, SummaryOffset, DataEnd, OpaqueRecord>;

/// A malformed, truncated or unsupported MCAP byte stream. offset() is the file offset where
/// the problem was found, reason() what was wrong there; what() carries both.
class McapError final : public std::runtime_error {
 public:
  McapError(std::uint64_t offset, const std::string& reason);
  std::uint64_t offset() const { return offset_; }
  const std::string& reason() const { return reason_; }

 private:
  std::uint64_t offset_;
  std::string reason_;
};

/// The opcode byte a record is written with.
std::uint8_t opcode_of(const Record& record);

/// Appends the whole record (prefix and content) to `out`.
void append_record(Bytes& out, const Record& record);

/// The CRC an Attachment record carries: of its encoded fields before the crc field.
std::uint32_t attachment_crc(const Attachment& attachment);

/// Appends a Message record whose data is taken from `data`, without building a Message first
/// (the writer's hot path: one copy of the sample, into the chunk buffer).
void append_message(Bytes& out, ChannelId channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                    std::uint64_t publish_time_ns, std::span<const std::uint8_t> data);

/// Decodes one record's content. `content_offset` is the file offset of content[0], used only in
/// error messages. Every length field is checked against the bytes actually present; any
/// violation throws McapError naming the record, the field and the offset. Unknown opcodes come
/// back as OpaqueRecord; opcode 0 is an error.
Record decode_record(std::uint8_t opcode, std::span<const std::uint8_t> content, std::uint64_t content_offset);

}  // namespace qvsim::mcap
