#include "mcap/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "mcap/split_parts.hpp"

namespace qvsim::mcap {
namespace {

// The Chunk record's prefix and fixed fields, filled in when the chunk is closed:
// opcode, content length, start time, end time, uncompressed size, CRC, compression string
// length (its bytes follow when compressed), records length.
constexpr std::size_t kChunkPrefixBytes = 1 + 8 + 8 + 8 + 8 + 4 + 4 + 8;

void put_at(Bytes& b, std::size_t at, std::uint64_t value, std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) {
    b[at + i] = static_cast<std::uint8_t>(value >> (8 * i));
  }
}

// Makes the new directory entry durable too: without it a power loss can lose the whole file.
void fsync_directory_of(const std::filesystem::path& path) {
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) {
    dir = ".";
  }
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

McapWriter::McapWriter(std::filesystem::path path, WriterOptions options)
    : options_(std::move(options)), base_path_(std::move(path)) {
  if (options_.chunk_size_bytes == 0) {
    throw std::invalid_argument("McapWriter: chunk_size_bytes must be > 0");
  }
  reset_chunk();
  open_file(base_path_);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; the header tells callers to close() first
  }
}

void McapWriter::open_file(const std::filesystem::path& path) {
  file_ = FileState{};
  file_.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (file_.fd < 0) {
    throw std::system_error(errno, std::generic_category(), "McapWriter: cannot create " + path.string());
  }
  paths_.push_back(path);
  if (options_.fsync) {
    fsync_directory_of(path);
  }
  // Magic, Header, and everything registered so far, so each split file describes itself.
  Bytes start(kMagic.begin(), kMagic.end());
  append_record(start, Header{options_.profile, options_.library});
  for (const Schema& s : schemas_) {
    append_record(start, s);
  }
  for (const Channel& c : channels_) {
    append_record(start, c);
  }
  for (const Metadata& m : metadata_) {
    const std::uint64_t at = start.size();
    append_record(start, m);
    file_.metadata_indexes.push_back(MetadataIndex{at, start.size() - at, m.name});
  }
  write_out(start);
}

void McapWriter::require_open() const {
  if (closed_) {
    throw std::logic_error(failed_ ? "McapWriter: used after an I/O error" : "McapWriter: used after close()");
  }
}

void McapWriter::fail_io() {
  const int err = errno;
  ::close(file_.fd);
  file_.fd = -1;
  closed_ = true;
  failed_ = true;
  throw std::system_error(err, std::generic_category(), "McapWriter: writing " + paths_.back().string());
}

void McapWriter::write_out(std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(file_.fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      fail_io();
    }
    done += static_cast<std::size_t>(n);
  }
  file_.data_crc.update(bytes);
  file_.bytes += bytes.size();
}

void McapWriter::write_record_now(const Record& record) {
  Bytes b;
  append_record(b, record);
  write_out(b);
}

void McapWriter::reset_chunk() {
  // A chunk that once held a huge message should not pin that memory for the rest of the run.
  if (chunk_.buffer.capacity() > 2 * (options_.chunk_size_bytes + kChunkPrefixBytes)) {
    chunk_.buffer = Bytes{};
  }
  chunk_.buffer.assign(kChunkPrefixBytes, 0);
  chunk_.index.clear();
  chunk_.message_count = 0;
  chunk_.start_time_ns = 0;
  chunk_.end_time_ns = 0;
}

SchemaId McapWriter::add_schema(std::string name, std::string encoding, Bytes data) {
  require_open();
  for (const Schema& s : schemas_) {
    if (s.name == name && s.encoding == encoding && s.data == data) {
      return s.id;
    }
  }
  if (schemas_.size() >= 0xFFFF) {
    throw std::length_error("McapWriter: more than 65535 schemas");
  }
  Schema s{static_cast<SchemaId>(schemas_.size() + 1), std::move(name), std::move(encoding), std::move(data)};
  write_record_now(s);
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

SchemaId McapWriter::add_omgidl_schema(std::string type_name, std::string_view idl) {
  return add_schema(std::move(type_name), "omgidl", Bytes(idl.begin(), idl.end()));
}

ChannelId McapWriter::add_channel(std::string topic, SchemaId schema_id, std::string message_encoding,
                                  KeyValues metadata) {
  require_open();
  for (const Channel& c : channels_) {
    if (c.topic == topic) {
      if (c.schema_id == schema_id && c.message_encoding == message_encoding && c.metadata == metadata) {
        return c.id;
      }
      throw std::invalid_argument("McapWriter: topic " + topic + " already has a different channel");
    }
  }
  return add_further_channel(std::move(topic), schema_id, std::move(message_encoding), std::move(metadata));
}

ChannelId McapWriter::add_further_channel(std::string topic, SchemaId schema_id, std::string message_encoding,
                                          KeyValues metadata) {
  require_open();
  if (schema_id != 0 && schema_id > schemas_.size()) {
    throw std::invalid_argument("McapWriter: channel " + topic + " refers to unknown schema " +
                                std::to_string(schema_id));
  }
  if (channels_.size() >= 0xFFFF) {
    throw std::length_error("McapWriter: more than 65535 channels");
  }
  Channel c{static_cast<ChannelId>(channels_.size() + 1), schema_id, std::move(topic), std::move(message_encoding),
            std::move(metadata)};
  write_record_now(c);
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::write_message(ChannelId channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, std::span<const std::uint8_t> data) {
  require_open();
  if (channel_id == 0 || channel_id > channels_.size()) {
    throw std::invalid_argument("McapWriter: unknown channel " + std::to_string(channel_id));
  }
  const bool duration_due = options_.split_duration_ns != 0 && file_.statistics.message_count > 0 &&
                            log_time_ns > file_.first_log_time_ns &&
                            log_time_ns - file_.first_log_time_ns >= options_.split_duration_ns;
  if (roll_pending_ || duration_due) {
    roll_file();
  }

  const std::uint64_t offset_in_records = chunk_.buffer.size() - kChunkPrefixBytes;
  append_message(chunk_.buffer, channel_id, sequence, log_time_ns, publish_time_ns, data);
  chunk_.index[channel_id].push_back(MessageIndexEntry{log_time_ns, offset_in_records});
  if (chunk_.message_count == 0) {
    chunk_.opened_at = std::chrono::steady_clock::now();
    chunk_.start_time_ns = log_time_ns;
    chunk_.end_time_ns = log_time_ns;
  }
  chunk_.start_time_ns = std::min(chunk_.start_time_ns, log_time_ns);
  chunk_.end_time_ns = std::max(chunk_.end_time_ns, log_time_ns);
  ++chunk_.message_count;

  Statistics& st = file_.statistics;
  if (st.message_count == 0) {
    file_.first_log_time_ns = log_time_ns;
    st.message_start_time_ns = log_time_ns;
    st.message_end_time_ns = log_time_ns;
  }
  st.message_start_time_ns = std::min(st.message_start_time_ns, log_time_ns);
  st.message_end_time_ns = std::max(st.message_end_time_ns, log_time_ns);
  ++st.message_count;
  ++st.channel_message_counts[channel_id];
  ++messages_written_;

  if (chunk_.buffer.size() - kChunkPrefixBytes >= options_.chunk_size_bytes) {
    flush();
  } else {
    flush_if_due();
  }
}

void McapWriter::write_metadata(std::string name, KeyValues metadata) {
  require_open();
  Metadata m{std::move(name), std::move(metadata)};
  const std::uint64_t at = file_.bytes;
  write_record_now(m);
  file_.metadata_indexes.push_back(MetadataIndex{at, file_.bytes - at, m.name});
  metadata_.push_back(std::move(m));
}

void McapWriter::write_attachment(Attachment a) {
  require_open();
  a.crc = attachment_crc(a);
  const std::uint64_t at = file_.bytes;
  write_record_now(a);
  file_.attachment_indexes.push_back(
      AttachmentIndex{at, file_.bytes - at, a.log_time_ns, a.create_time_ns, a.data.size(), a.name, a.media_type});
}

void McapWriter::flush_if_due() {
  require_open();
  if (chunk_.message_count > 0 && std::chrono::steady_clock::now() - chunk_.opened_at >= options_.flush_period) {
    flush();
  }
}

void McapWriter::flush() {
  require_open();
  if (chunk_.message_count == 0) {
    return;
  }
  Bytes& b = chunk_.buffer;
  const std::span<const std::uint8_t> records = std::span<const std::uint8_t>(b).subspan(kChunkPrefixBytes);
  const std::uint64_t records_size = records.size();
  const std::uint32_t records_crc = crc32(records);
  // Uncompressed, the Chunk is written from the buffer itself, its reserved prefix filled in;
  // compressed, from `packed_`: the same fields, the compression name, the compressed records.
  const std::string_view compression = compression_name(options_.compression);
  Bytes compressed;
  if (options_.compression != Compression::none) {
    compressed = compress_records(options_.compression, records);
    packed_.assign(kChunkPrefixBytes + compression.size(), 0);
  }
  Bytes* out = options_.compression == Compression::none ? &b : &packed_;
  const std::uint64_t stored_size = options_.compression == Compression::none ? records_size : compressed.size();
  Bytes& h = *out;
  h[0] = static_cast<std::uint8_t>(Opcode::chunk);
  put_at(h, 1, kChunkPrefixBytes + compression.size() - kRecordPrefixBytes + stored_size, 8);
  put_at(h, 9, chunk_.start_time_ns, 8);
  put_at(h, 17, chunk_.end_time_ns, 8);
  put_at(h, 25, records_size, 8);
  put_at(h, 33, records_crc, 4);
  put_at(h, 37, compression.size(), 4);  // "" uncompressed
  std::copy(compression.begin(), compression.end(), h.begin() + 41);
  put_at(h, 41 + compression.size(), stored_size, 8);
  h.insert(h.end(), compressed.begin(), compressed.end());

  ChunkIndex ci;
  ci.message_start_time_ns = chunk_.start_time_ns;
  ci.message_end_time_ns = chunk_.end_time_ns;
  ci.chunk_start_offset = file_.bytes;
  ci.chunk_length = out->size();
  ci.compression = std::string(compression);
  ci.compressed_size = stored_size;
  ci.uncompressed_size = records_size;
  // The message indexes travel in the same write as their chunk: a chunk on disk always has them.
  for (auto& [channel_id, entries] : chunk_.index) {
    ci.message_index_offsets[channel_id] = file_.bytes + out->size();
    append_record(*out, MessageIndex{channel_id, std::move(entries)});
  }
  ci.message_index_length = out->size() - ci.chunk_length;

  write_out(*out);
  if (options_.fsync && ::fsync(file_.fd) != 0) {
    fail_io();
  }
  append_record(file_.chunk_index_records, ci);
  ++file_.statistics.chunk_count;
  messages_flushed_ += chunk_.message_count;
  ++chunks_flushed_;
  if (options_.split_size_bytes != 0 && file_.bytes >= options_.split_size_bytes) {
    roll_pending_ = true;
  }
  reset_chunk();
}

void McapWriter::finish_file() {
  flush();
  Bytes tail;
  append_record(tail, DataEnd{file_.data_crc.value()});
  const std::uint64_t base = file_.bytes;  // file offset of tail[0]
  const std::size_t summary_begin = tail.size();

  std::vector<SummaryOffset> offsets;
  auto group = [&](Opcode op, auto&& records) {
    const std::size_t start = tail.size();
    for (const auto& r : records) {
      append_record(tail, r);
    }
    if (tail.size() > start) {
      offsets.push_back(SummaryOffset{static_cast<std::uint8_t>(op), base + start, tail.size() - start});
    }
  };
  Statistics st = file_.statistics;
  st.schema_count = static_cast<std::uint16_t>(schemas_.size());
  st.channel_count = static_cast<std::uint32_t>(channels_.size());
  st.metadata_count = static_cast<std::uint32_t>(file_.metadata_indexes.size());
  st.attachment_count = static_cast<std::uint32_t>(file_.attachment_indexes.size());
  for (const Channel& c : channels_) {
    st.channel_message_counts.try_emplace(c.id, 0);
  }
  group(Opcode::schema, schemas_);
  group(Opcode::channel, channels_);
  if (!file_.chunk_index_records.empty()) {
    offsets.push_back(SummaryOffset{static_cast<std::uint8_t>(Opcode::chunk_index), base + tail.size(),
                                    file_.chunk_index_records.size()});
    tail.insert(tail.end(), file_.chunk_index_records.begin(), file_.chunk_index_records.end());
  }
  group(Opcode::attachment_index, file_.attachment_indexes);
  group(Opcode::metadata_index, file_.metadata_indexes);
  group(Opcode::statistics, std::vector<Statistics>{st});

  const std::size_t offsets_begin = tail.size();
  for (const SummaryOffset& o : offsets) {
    append_record(tail, o);
  }

  Footer footer;
  footer.summary_start = base + summary_begin;
  footer.summary_offset_start = base + offsets_begin;
  const std::size_t footer_begin = tail.size();
  append_record(tail, footer);
  // Summary CRC: from the summary start through the footer's summary_offset_start field.
  const std::size_t crc_end = footer_begin + kRecordPrefixBytes + 16;
  const std::uint32_t summary_crc =
      crc32(std::span<const std::uint8_t>(tail).subspan(summary_begin, crc_end - summary_begin));
  put_at(tail, crc_end, summary_crc, 4);
  tail.insert(tail.end(), kMagic.begin(), kMagic.end());

  write_out(tail);
  if (options_.fsync && ::fsync(file_.fd) != 0) {
    fail_io();
  }
  if (::close(file_.fd) != 0) {
    file_.fd = -1;
    fail_io();
  }
  file_.fd = -1;
}

void McapWriter::roll_file() {
  finish_file();
  roll_pending_ = false;
  open_file(split_part_path(base_path_, paths_.size()));
}

void McapWriter::close() {
  if (closed_) {
    return;
  }
  finish_file();
  closed_ = true;
}

WriterProgress McapWriter::progress() const {
  return WriterProgress{messages_written_, messages_flushed_, chunks_flushed_,
                        chunk_.buffer.size() - kChunkPrefixBytes, file_.bytes};
}

}  // namespace qvsim::mcap
