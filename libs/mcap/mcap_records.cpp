#include "mcap/mcap_records.hpp"

#include "mcap/crc32.hpp"

#include <cstring>
#include <limits>
#include <type_traits>

namespace qvsim::mcap {
namespace {

// ---- encoding -------------------------------------------------------------------------------

template <typename T>
void put_int(Bytes& out, T value) {
  static_assert(std::is_unsigned_v<T>);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  }
}

void put_bytes(Bytes& out, std::span<const std::uint8_t> bytes) { out.insert(out.end(), bytes.begin(), bytes.end()); }

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// A uint32 length prefix that cannot hold the field is a caller error, not silent truncation.
std::uint32_t length32(std::size_t n, const char* field) {
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error(std::string("MCAP field ") + field + " longer than 4 GiB");
  }
  return static_cast<std::uint32_t>(n);
}

void put_string(Bytes& out, const std::string& s) {
  put_int(out, length32(s.size(), "string"));
  put_bytes(out, as_bytes(s));
}

// Maps and arrays carry the byte length of their entries: reserve it, write, then patch.
template <typename Fn>
void put_length_prefixed(Bytes& out, const char* field, Fn&& write_entries) {
  const std::size_t at = out.size();
  put_int<std::uint32_t>(out, 0);
  write_entries();
  const std::uint32_t n = length32(out.size() - at - 4, field);
  for (std::size_t i = 0; i < 4; ++i) {
    out[at + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
}

void put_key_values(Bytes& out, const KeyValues& map) {
  put_length_prefixed(out, "map", [&] {
    for (const auto& [key, value] : map) {
      put_string(out, key);
      put_string(out, value);
    }
  });
}

void put_u16_u64_map(Bytes& out, const std::map<std::uint16_t, std::uint64_t>& map) {
  put_length_prefixed(out, "map", [&] {
    for (const auto& [key, value] : map) {
      put_int(out, key);
      put_int(out, value);
    }
  });
}

void put_content(Bytes& out, const Header& r) {
  put_string(out, r.profile);
  put_string(out, r.library);
}
void put_content(Bytes& out, const Footer& r) {
  put_int(out, r.summary_start);
  put_int(out, r.summary_offset_start);
  put_int(out, r.summary_crc);
}
void put_content(Bytes& out, const Schema& r) {
  put_int(out, r.id);
  put_string(out, r.name);
  put_string(out, r.encoding);
  put_int(out, length32(r.data.size(), "schema.data"));
  put_bytes(out, r.data);
}
void put_content(Bytes& out, const Channel& r) {
  put_int(out, r.id);
  put_int(out, r.schema_id);
  put_string(out, r.topic);
  put_string(out, r.message_encoding);
  put_key_values(out, r.metadata);
}
void put_content(Bytes& out, const Message& r) {
  put_int(out, r.channel_id);
  put_int(out, r.sequence);
  put_int(out, r.log_time_ns);
  put_int(out, r.publish_time_ns);
  put_bytes(out, r.data);
}
void put_content(Bytes& out, const Chunk& r) {
  put_int(out, r.message_start_time_ns);
  put_int(out, r.message_end_time_ns);
  put_int(out, r.uncompressed_size);
  put_int(out, r.uncompressed_crc);
  put_string(out, r.compression);
  put_int<std::uint64_t>(out, r.records.size());
  put_bytes(out, r.records);
}
void put_content(Bytes& out, const MessageIndex& r) {
  put_int(out, r.channel_id);
  put_length_prefixed(out, "message_index.records", [&] {
    for (const MessageIndexEntry& e : r.records) {
      put_int(out, e.log_time_ns);
      put_int(out, e.offset);
    }
  });
}
void put_content(Bytes& out, const ChunkIndex& r) {
  put_int(out, r.message_start_time_ns);
  put_int(out, r.message_end_time_ns);
  put_int(out, r.chunk_start_offset);
  put_int(out, r.chunk_length);
  put_u16_u64_map(out, r.message_index_offsets);
  put_int(out, r.message_index_length);
  put_string(out, r.compression);
  put_int(out, r.compressed_size);
  put_int(out, r.uncompressed_size);
}
// Attachment fields before the crc, which covers exactly these bytes.
void put_attachment_fields(Bytes& out, const Attachment& r) {
  put_int(out, r.log_time_ns);
  put_int(out, r.create_time_ns);
  put_string(out, r.name);
  put_string(out, r.media_type);
  put_int<std::uint64_t>(out, r.data.size());
  put_bytes(out, r.data);
}
void put_content(Bytes& out, const Attachment& r) {
  put_attachment_fields(out, r);
  put_int(out, r.crc);
}
void put_content(Bytes& out, const AttachmentIndex& r) {
  put_int(out, r.offset);
  put_int(out, r.length);
  put_int(out, r.log_time_ns);
  put_int(out, r.create_time_ns);
  put_int(out, r.data_size);
  put_string(out, r.name);
  put_string(out, r.media_type);
}
void put_content(Bytes& out, const Statistics& r) {
  put_int(out, r.message_count);
  put_int(out, r.schema_count);
  put_int(out, r.channel_count);
  put_int(out, r.attachment_count);
  put_int(out, r.metadata_count);
  put_int(out, r.chunk_count);
  put_int(out, r.message_start_time_ns);
  put_int(out, r.message_end_time_ns);
  put_u16_u64_map(out, r.channel_message_counts);
}
void put_content(Bytes& out, const Metadata& r) {
  put_string(out, r.name);
  put_key_values(out, r.metadata);
}
void put_content(Bytes& out, const MetadataIndex& r) {
  put_int(out, r.offset);
  put_int(out, r.length);
  put_string(out, r.name);
}
void put_content(Bytes& out, const SummaryOffset& r) {
  put_int(out, r.group_opcode);
  put_int(out, r.group_start);
  put_int(out, r.group_length);
}
void put_content(Bytes& out, const DataEnd& r) { put_int(out, r.data_section_crc); }
void put_content(Bytes& out, const OpaqueRecord& r) { put_bytes(out, r.content); }

template <typename T>
constexpr Opcode opcode_for() {
  if constexpr (std::is_same_v<T, Header>) return Opcode::header;
  else if constexpr (std::is_same_v<T, Footer>) return Opcode::footer;
  else if constexpr (std::is_same_v<T, Schema>) return Opcode::schema;
  else if constexpr (std::is_same_v<T, Channel>) return Opcode::channel;
  else if constexpr (std::is_same_v<T, Message>) return Opcode::message;
  else if constexpr (std::is_same_v<T, Chunk>) return Opcode::chunk;
  else if constexpr (std::is_same_v<T, MessageIndex>) return Opcode::message_index;
  else if constexpr (std::is_same_v<T, ChunkIndex>) return Opcode::chunk_index;
  else if constexpr (std::is_same_v<T, Attachment>) return Opcode::attachment;
  else if constexpr (std::is_same_v<T, AttachmentIndex>) return Opcode::attachment_index;
  else if constexpr (std::is_same_v<T, Statistics>) return Opcode::statistics;
  else if constexpr (std::is_same_v<T, Metadata>) return Opcode::metadata;
  else if constexpr (std::is_same_v<T, MetadataIndex>) return Opcode::metadata_index;
  else if constexpr (std::is_same_v<T, SummaryOffset>) return Opcode::summary_offset;
  else return Opcode::data_end;
}

// ---- decoding -------------------------------------------------------------------------------

// Bounds-checked reader over one record's content. Every read states the field it is for, so a
// failure says which field of which record at which file offset overran the record.
class Cursor final {
 public:
  Cursor(std::span<const std::uint8_t> bytes, std::uint64_t file_offset, const char* record)
      : bytes_(bytes), file_offset_(file_offset), record_(record) {}

  template <typename T>
  T read_int(const char* field) {
    const std::span<const std::uint8_t> b = take(sizeof(T), field);
    T value = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      value = static_cast<T>(value | static_cast<T>(static_cast<T>(b[i]) << (8 * i)));
    }
    return value;
  }

  std::span<const std::uint8_t> take(std::uint64_t n, const char* field) {
    if (n > remaining()) {
      fail(field, "needs " + std::to_string(n) + " bytes but only " + std::to_string(remaining()) +
                      " are left in the record");
    }
    const std::span<const std::uint8_t> b = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return b;
  }

  std::string read_string(const char* field) {
    const std::span<const std::uint8_t> b = take(read_int<std::uint32_t>(field), field);
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }

  Bytes read_bytes32(const char* field) {
    const std::span<const std::uint8_t> b = take(read_int<std::uint32_t>(field), field);
    return {b.begin(), b.end()};
  }

  Bytes read_bytes64(const char* field) {
    const std::span<const std::uint8_t> b = take(read_int<std::uint64_t>(field), field);
    return {b.begin(), b.end()};
  }

  Bytes read_rest() {
    const std::span<const std::uint8_t> b = bytes_.subspan(pos_);
    pos_ = bytes_.size();
    return {b.begin(), b.end()};
  }

  /// A sub-cursor over the next `uint32 length` bytes (the entries of a Map or Array).
  Cursor read_sized32(const char* field) {
    const std::uint64_t at = file_offset_ + pos_ + 4;
    const std::span<const std::uint8_t> b = take(read_int<std::uint32_t>(field), field);
    return Cursor(b, at, record_);
  }

  std::uint64_t remaining() const { return bytes_.size() - pos_; }
  bool empty() const { return pos_ == bytes_.size(); }

  [[noreturn]] void fail(const char* field, const std::string& what) const {
    throw McapError(file_offset_ + pos_, std::string(record_) + "." + field + ": " + what);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::uint64_t file_offset_;
  const char* record_;
};

KeyValues read_key_values(Cursor& c, const char* field) {
  Cursor entries = c.read_sized32(field);
  KeyValues map;
  while (!entries.empty()) {
    std::string key = entries.read_string(field);
    std::string value = entries.read_string(field);
    if (!map.emplace(std::move(key), std::move(value)).second) {
      entries.fail(field, "duplicate key");
    }
  }
  return map;
}

std::map<std::uint16_t, std::uint64_t> read_u16_u64_map(Cursor& c, const char* field) {
  Cursor entries = c.read_sized32(field);
  std::map<std::uint16_t, std::uint64_t> map;
  while (!entries.empty()) {
    const auto key = entries.read_int<std::uint16_t>(field);
    const auto value = entries.read_int<std::uint64_t>(field);
    if (!map.emplace(key, value).second) {
      entries.fail(field, "duplicate key " + std::to_string(key));
    }
  }
  return map;
}

Record decode_known(Opcode op, Cursor& c) {
  switch (op) {
    case Opcode::header: {
      Header r;
      r.profile = c.read_string("profile");
      r.library = c.read_string("library");
      return r;
    }
    case Opcode::footer: {
      Footer r;
      r.summary_start = c.read_int<std::uint64_t>("summary_start");
      r.summary_offset_start = c.read_int<std::uint64_t>("summary_offset_start");
      r.summary_crc = c.read_int<std::uint32_t>("summary_crc");
      return r;
    }
    case Opcode::schema: {
      Schema r;
      r.id = c.read_int<std::uint16_t>("id");
      r.name = c.read_string("name");
      r.encoding = c.read_string("encoding");
      r.data = c.read_bytes32("data");
      return r;
    }
    case Opcode::channel: {
      Channel r;
      r.id = c.read_int<std::uint16_t>("id");
      r.schema_id = c.read_int<std::uint16_t>("schema_id");
      r.topic = c.read_string("topic");
      r.message_encoding = c.read_string("message_encoding");
      r.metadata = read_key_values(c, "metadata");
      return r;
    }
    case Opcode::message: {
      Message r;
      r.channel_id = c.read_int<std::uint16_t>("channel_id");
      r.sequence = c.read_int<std::uint32_t>("sequence");
      r.log_time_ns = c.read_int<std::uint64_t>("log_time");
      r.publish_time_ns = c.read_int<std::uint64_t>("publish_time");
      r.data = c.read_rest();
      return r;
    }
    case Opcode::chunk: {
      Chunk r;
      r.message_start_time_ns = c.read_int<std::uint64_t>("message_start_time");
      r.message_end_time_ns = c.read_int<std::uint64_t>("message_end_time");
      r.uncompressed_size = c.read_int<std::uint64_t>("uncompressed_size");
      r.uncompressed_crc = c.read_int<std::uint32_t>("uncompressed_crc");
      r.compression = c.read_string("compression");
      r.records = c.read_bytes64("records");
      return r;
    }
    case Opcode::message_index: {
      MessageIndex r;
      r.channel_id = c.read_int<std::uint16_t>("channel_id");
      Cursor entries = c.read_sized32("records");
      if (entries.remaining() % 16 != 0) {
        entries.fail("records", "array length " + std::to_string(entries.remaining()) +
                                    " is not a multiple of the 16-byte entry");
      }
      r.records.reserve(static_cast<std::size_t>(entries.remaining() / 16));
      while (!entries.empty()) {
        MessageIndexEntry e;
        e.log_time_ns = entries.read_int<std::uint64_t>("records");
        e.offset = entries.read_int<std::uint64_t>("records");
        r.records.push_back(e);
      }
      return r;
    }
    case Opcode::chunk_index: {
      ChunkIndex r;
      r.message_start_time_ns = c.read_int<std::uint64_t>("message_start_time");
      r.message_end_time_ns = c.read_int<std::uint64_t>("message_end_time");
      r.chunk_start_offset = c.read_int<std::uint64_t>("chunk_start_offset");
      r.chunk_length = c.read_int<std::uint64_t>("chunk_length");
      r.message_index_offsets = read_u16_u64_map(c, "message_index_offsets");
      r.message_index_length = c.read_int<std::uint64_t>("message_index_length");
      r.compression = c.read_string("compression");
      r.compressed_size = c.read_int<std::uint64_t>("compressed_size");
      r.uncompressed_size = c.read_int<std::uint64_t>("uncompressed_size");
      return r;
    }
    case Opcode::statistics: {
      Statistics r;
      r.message_count = c.read_int<std::uint64_t>("message_count");
      r.schema_count = c.read_int<std::uint16_t>("schema_count");
      r.channel_count = c.read_int<std::uint32_t>("channel_count");
      r.attachment_count = c.read_int<std::uint32_t>("attachment_count");
      r.metadata_count = c.read_int<std::uint32_t>("metadata_count");
      r.chunk_count = c.read_int<std::uint32_t>("chunk_count");
      r.message_start_time_ns = c.read_int<std::uint64_t>("message_start_time");
      r.message_end_time_ns = c.read_int<std::uint64_t>("message_end_time");
      r.channel_message_counts = read_u16_u64_map(c, "channel_message_counts");
      return r;
    }
    case Opcode::metadata: {
      Metadata r;
      r.name = c.read_string("name");
      r.metadata = read_key_values(c, "metadata");
      return r;
    }
    case Opcode::metadata_index: {
      MetadataIndex r;
      r.offset = c.read_int<std::uint64_t>("offset");
      r.length = c.read_int<std::uint64_t>("length");
      r.name = c.read_string("name");
      return r;
    }
    case Opcode::summary_offset: {
      SummaryOffset r;
      r.group_opcode = c.read_int<std::uint8_t>("group_opcode");
      r.group_start = c.read_int<std::uint64_t>("group_start");
      r.group_length = c.read_int<std::uint64_t>("group_length");
      return r;
    }
    case Opcode::data_end: {
      DataEnd r;
      r.data_section_crc = c.read_int<std::uint32_t>("data_section_crc");
      return r;
    }
    case Opcode::attachment: {
      Attachment r;
      r.log_time_ns = c.read_int<std::uint64_t>("log_time");
      r.create_time_ns = c.read_int<std::uint64_t>("create_time");
      r.name = c.read_string("name");
      r.media_type = c.read_string("media_type");
      r.data = c.read_bytes64("data");
      r.crc = c.read_int<std::uint32_t>("crc");
      return r;
    }
    case Opcode::attachment_index: {
      AttachmentIndex r;
      r.offset = c.read_int<std::uint64_t>("offset");
      r.length = c.read_int<std::uint64_t>("length");
      r.log_time_ns = c.read_int<std::uint64_t>("log_time");
      r.create_time_ns = c.read_int<std::uint64_t>("create_time");
      r.data_size = c.read_int<std::uint64_t>("data_size");
      r.name = c.read_string("name");
      r.media_type = c.read_string("media_type");
      return r;
    }
  }
  return OpaqueRecord{static_cast<std::uint8_t>(op), c.read_rest()};
}

const char* record_name(std::uint8_t opcode) {
  static constexpr std::array<const char*, 16> kNames = {
      "invalid",    "Header",     "Footer",          "Schema",     "Channel",       "Message",
      "Chunk",      "MessageIndex", "ChunkIndex",    "Attachment", "AttachmentIndex", "Statistics",
      "Metadata",   "MetadataIndex", "SummaryOffset", "DataEnd"};
  return opcode < kNames.size() ? kNames[opcode] : "Record";
}

}  // namespace

McapError::McapError(std::uint64_t offset, const std::string& reason)
    : std::runtime_error("MCAP error at byte " + std::to_string(offset) + ": " + reason),
      offset_(offset),
      reason_(reason) {}

std::uint8_t opcode_of(const Record& record) {
  return std::visit(
      [](const auto& r) -> std::uint8_t {
        using T = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<T, OpaqueRecord>) {
          return r.opcode;
        } else {
          return static_cast<std::uint8_t>(opcode_for<T>());
        }
      },
      record);
}

void append_record(Bytes& out, const Record& record) {
  out.push_back(opcode_of(record));
  const std::size_t length_at = out.size();
  put_int<std::uint64_t>(out, 0);
  std::visit([&](const auto& r) { put_content(out, r); }, record);
  const std::uint64_t n = out.size() - length_at - 8;
  for (std::size_t i = 0; i < 8; ++i) {
    out[length_at + i] = static_cast<std::uint8_t>(n >> (8 * i));
  }
}

std::uint32_t attachment_crc(const Attachment& attachment) {
  Bytes fields;
  put_attachment_fields(fields, attachment);
  return crc32(fields);
}

void append_message(Bytes& out, ChannelId channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                    std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  out.push_back(static_cast<std::uint8_t>(Opcode::message));
  put_int<std::uint64_t>(out, 2 + 4 + 8 + 8 + data.size());
  put_int(out, channel_id);
  put_int(out, sequence);
  put_int(out, log_time_ns);
  put_int(out, publish_time_ns);
  put_bytes(out, data);
}

Record decode_record(std::uint8_t opcode, std::span<const std::uint8_t> content, std::uint64_t content_offset) {
  if (opcode == 0) {
    throw McapError(content_offset, "opcode 0x00 is not a valid MCAP record");
  }
  Cursor cursor(content, content_offset, record_name(opcode));
  if (opcode > static_cast<std::uint8_t>(Opcode::data_end)) {
    return OpaqueRecord{opcode, cursor.read_rest()};
  }
  return decode_known(static_cast<Opcode>(opcode), cursor);
}

}  // namespace qvsim::mcap
