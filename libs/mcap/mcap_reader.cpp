#include "mcap/mcap_reader.hpp"

#include "mcap/chunk_compression.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <system_error>
#include <type_traits>

namespace qvsim::mcap {
namespace {

constexpr std::uint8_t op(Opcode o) { return static_cast<std::uint8_t>(o); }

std::uint64_t get_le(std::span<const std::uint8_t> b, std::size_t at, std::size_t width) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < width; ++i) {
    v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  }
  return v;
}

std::string hex(std::uint8_t opcode) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  return std::string("0x") + kDigits[opcode >> 4] + kDigits[opcode & 0xF];
}

// Besides the records qvsim writes: attachments, extension records (>= 0x80) and opcodes a later
// minor version of the spec may add (0x10-0x7F); the spec keeps files forward compatible, so a
// reader skips those it does not know.
bool allowed_in_data(std::uint8_t o) {
  return o == op(Opcode::schema) || o == op(Opcode::channel) || o == op(Opcode::message) ||
         o == op(Opcode::chunk) || o == op(Opcode::message_index) || o == op(Opcode::attachment) ||
         o == op(Opcode::metadata) || o == op(Opcode::data_end) || o > op(Opcode::data_end);
}

bool allowed_in_summary(std::uint8_t o) {
  return o == op(Opcode::schema) || o == op(Opcode::channel) || o == op(Opcode::chunk_index) ||
         o == op(Opcode::attachment_index) || o == op(Opcode::statistics) || o == op(Opcode::metadata_index) ||
         o == op(Opcode::summary_offset) || o > op(Opcode::data_end);
}

bool allowed_in_chunk(std::uint8_t o) {
  return o == op(Opcode::schema) || o == op(Opcode::channel) || o == op(Opcode::message) || o > op(Opcode::data_end);
}

const char* section_name(std::uint8_t o) {
  return o == op(Opcode::header) ? "Header" : o == op(Opcode::footer) ? "Footer" : "record";
}

// Splits a run of records held in memory (a chunk's records, the summary section) into
// records. `base` is the file offset of bytes[0].
template <typename Fn>
void for_each_record(std::span<const std::uint8_t> bytes, std::uint64_t base, Fn&& fn) {
  std::size_t at = 0;
  while (at < bytes.size()) {
    const std::size_t left = bytes.size() - at;
    if (left < kRecordPrefixBytes) {
      throw McapError(base + at, std::to_string(left) + " stray bytes, too few for a record prefix");
    }
    const std::uint8_t opcode = bytes[at];
    const std::uint64_t length = get_le(bytes, at + 1, 8);
    if (opcode == 0) {
      throw McapError(base + at, "record opcode 0x00 is invalid (zeroed or corrupt data)");
    }
    if (length > left - kRecordPrefixBytes) {
      throw McapError(base + at, "record " + hex(opcode) + " claims " + std::to_string(length) +
                                     " content bytes but only " + std::to_string(left - kRecordPrefixBytes) +
                                     " are left in the enclosing block");
    }
    const auto content = bytes.subspan(at + kRecordPrefixBytes, static_cast<std::size_t>(length));
    fn(RecordAt{base + at, kRecordPrefixBytes + length, false, false,
                decode_record(opcode, content, base + at + kRecordPrefixBytes)});
    at += static_cast<std::size_t>(kRecordPrefixBytes + length);
  }
}

// File offset of a Chunk's records field: prefix, 3 x uint64 + uint32, the compression
// string, the uint64 records length.
std::uint64_t chunk_records_offset(std::uint64_t chunk_offset, const Chunk& c) {
  return chunk_offset + kRecordPrefixBytes + 8 + 8 + 8 + 4 + 4 + c.compression.size() + 8;
}

// A chunk's uncompressed records: its records field itself, or that field decompressed into
// `storage` (chunk_compression.hpp bounds the size before anything is allocated); either way
// checked against the declared uncompressed size and CRC.
std::span<const std::uint8_t> chunk_records(const Chunk& c, std::uint64_t chunk_offset, Bytes& storage) {
  std::span<const std::uint8_t> records = c.records;
  if (c.compression.empty()) {
    if (c.uncompressed_size != c.records.size()) {
      throw McapError(chunk_offset, "chunk uncompressed_size " + std::to_string(c.uncompressed_size) +
                                        " differs from its " + std::to_string(c.records.size()) + " record bytes");
    }
  } else {
    storage = decompress_records(c.compression, c.records, c.uncompressed_size, chunk_offset);
    records = storage;
  }
  if (c.uncompressed_crc != 0 && crc32(records) != c.uncompressed_crc) {
    throw McapError(chunk_offset, c.compression.empty() ? "chunk CRC mismatch (records damaged)"
                                                        : "chunk CRC mismatch (uncompressed records damaged)");
  }
  return records;
}

// Splits a chunk's uncompressed records. In an uncompressed chunk every record has its file
// offset; in a compressed one it has none, so each record and each problem is placed at the
// Chunk, a problem's reason saying where in the uncompressed records it lies.
template <typename Fn>
void for_each_chunk_record(const Chunk& c, std::uint64_t chunk_offset, std::span<const std::uint8_t> records, Fn&& fn) {
  if (c.compression.empty()) {
    for_each_record(records, chunk_records_offset(chunk_offset, c), fn);
    return;
  }
  try {
    for_each_record(records, 0, fn);
  } catch (const McapError& e) {
    throw McapError(chunk_offset, "in the chunk's " + c.compression + "-compressed records, at uncompressed byte " +
                                      std::to_string(e.offset()) + ": " + e.reason());
  }
}

}  // namespace

McapReader::McapReader(const std::filesystem::path& path, ReadMode mode) : mode_(mode) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::system_error(errno, std::generic_category(), "McapReader: cannot open " + path.string());
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw std::system_error(err, std::generic_category(), "McapReader: cannot stat " + path.string());
  }
  status_.file_size = static_cast<std::uint64_t>(st.st_size);
  const std::uint64_t n = std::min<std::uint64_t>(kMagic.size(), status_.file_size);
  Bytes start;
  try {
    start = read_at(0, n);
  } catch (const McapError&) {
    ::close(fd_);
    throw;
  }
  if (!std::equal(start.begin(), start.end(), kMagic.begin())) {
    ::close(fd_);
    throw McapError(0, "not an MCAP file (the leading magic bytes are wrong)");
  }
}

McapReader::~McapReader() { ::close(fd_); }

Bytes McapReader::read_at(std::uint64_t offset, std::uint64_t n) const {
  // Callers have checked offset + n <= file size, so this allocation is bounded by the file.
  Bytes b(static_cast<std::size_t>(n));
  std::size_t done = 0;
  while (done < b.size()) {
    const ssize_t got = ::pread(fd_, b.data() + done, b.size() - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) {
      continue;
    }
    if (got <= 0) {
      throw McapError(offset + done, got == 0 ? "file shrank while being read" : "read error");
    }
    done += static_cast<std::size_t>(got);
  }
  return b;
}

std::optional<RecordAt> McapReader::next() {
  std::optional<RecordAt> r = scan();
  if (r && std::holds_alternative<OpaqueRecord>(r->record)) {
    ++status_.skipped_records[std::get<OpaqueRecord>(r->record).opcode];
  }
  return r;
}

std::optional<RecordAt> McapReader::scan() {
  if (!pending_.empty()) {
    RecordAt r = std::move(pending_.front());
    pending_.pop_front();
    return r;
  }
  if (done_) {
    return std::nullopt;
  }
  try {
    RecordAt r = step();
    status_.valid_bytes = pos_;
    if (section_ == Section::end) {
      done_ = true;
      status_.complete = true;
      status_.valid_bytes = status_.file_size;  // the trailing magic, checked with the Footer
    }
    return r;
  } catch (const McapError& e) {
    done_ = true;
    pending_.clear();
    if (mode_ == ReadMode::strict) {
      throw;
    }
    status_.stop = e;
    return std::nullopt;
  }
}

RecordAt McapReader::step() {
  const std::uint64_t size = status_.file_size;
  if (section_ == Section::magic) {
    if (size < kMagic.size()) {
      throw McapError(size, "file ends inside the leading magic");
    }
    data_crc_.update(kMagic);
    pos_ = kMagic.size();
    status_.valid_bytes = pos_;
    section_ = Section::header;
  }
  const std::uint64_t left = size - pos_;
  if (left == 0) {
    throw McapError(pos_, section_ == Section::header ? "file ends before the Header"
                                                      : "file ends without a Footer (cut short, or never closed)");
  }
  if (left < kRecordPrefixBytes) {
    throw McapError(pos_, "file ends inside a record prefix (" + std::to_string(left) + " bytes left)");
  }
  const Bytes prefix = read_at(pos_, kRecordPrefixBytes);
  const std::uint8_t opcode = prefix[0];
  const std::uint64_t length = get_le(prefix, 1, 8);
  if (opcode == 0) {
    throw McapError(pos_, "record opcode 0x00 is invalid (zeroed or corrupt data)");
  }
  if (length > left - kRecordPrefixBytes) {
    throw McapError(pos_, "record " + hex(opcode) + " claims " + std::to_string(length) +
                              " content bytes but the file has only " + std::to_string(left - kRecordPrefixBytes) +
                              " after its prefix (truncated or corrupt)");
  }
  const Bytes content = read_at(pos_ + kRecordPrefixBytes, length);
  RecordAt r{pos_, kRecordPrefixBytes + length, false, false, decode_record(opcode, content, pos_ + kRecordPrefixBytes)};

  switch (section_) {
    case Section::header:
      if (opcode != op(Opcode::header)) {
        throw McapError(pos_, "the first record is " + hex(opcode) + ", not a Header");
      }
      section_ = Section::data;
      break;
    case Section::data:
      if (!allowed_in_data(opcode)) {
        throw McapError(pos_, std::string(section_name(opcode)) + " record " + hex(opcode) +
                                  " is not allowed in the data section");
      }
      break;
    case Section::summary:
      if (opcode != op(Opcode::footer) && !allowed_in_summary(opcode)) {
        throw McapError(pos_, std::string(section_name(opcode)) + " record " + hex(opcode) +
                                  " is not allowed in the summary section");
      }
      break;
    case Section::magic:
    case Section::end:
      break;
  }

  if (opcode == op(Opcode::data_end)) {
    // The data section CRC covers every byte before the DataEnd record.
    const std::uint32_t stored = std::get<DataEnd>(r.record).data_section_crc;
    if (stored != 0 && stored != data_crc_.value()) {
      throw McapError(pos_, "data section CRC mismatch (stored " + std::to_string(stored) + ", computed " +
                                std::to_string(data_crc_.value()) + ")");
    }
    section_ = Section::summary;
    summary_start_ = pos_ + r.length;
  } else if (opcode == op(Opcode::footer)) {
    check_footer(std::get<Footer>(r.record), prefix, content);
    section_ = Section::end;
  } else {
    check(r);
    Crc32& crc = section_ == Section::summary ? summary_crc_ : data_crc_;
    crc.update(prefix);
    crc.update(content);
  }
  pos_ += r.length;
  return r;
}

void McapReader::check_footer(const Footer& f, std::span<const std::uint8_t> prefix,
                              std::span<const std::uint8_t> content) {
  const std::uint64_t size = status_.file_size;
  if (f.summary_start != 0 && f.summary_start != summary_start_) {
    throw McapError(pos_, "Footer summary_start " + std::to_string(f.summary_start) +
                              " is not where the summary starts (" + std::to_string(summary_start_) + ")");
  }
  if (f.summary_offset_start != 0 && (f.summary_offset_start < summary_start_ || f.summary_offset_start > pos_)) {
    throw McapError(pos_, "Footer summary_offset_start " + std::to_string(f.summary_offset_start) +
                              " lies outside the summary section");
  }
  if (f.summary_crc != 0) {
    // From the summary start through the footer's summary_offset_start field.
    Crc32 crc = summary_crc_;
    crc.update(prefix);
    crc.update(content.first(16));
    if (crc.value() != f.summary_crc) {
      throw McapError(pos_, "summary CRC mismatch (stored " + std::to_string(f.summary_crc) + ", computed " +
                                std::to_string(crc.value()) + ")");
    }
  }
  const std::uint64_t after = pos_ + kRecordPrefixBytes + content.size();
  if (size - after < kMagic.size()) {
    throw McapError(after, "file ends inside the trailing magic");
  }
  const Bytes magic = read_at(after, kMagic.size());
  if (!std::equal(magic.begin(), magic.end(), kMagic.begin())) {
    throw McapError(after, "the Footer is not followed by the MCAP magic");
  }
  if (size - after != kMagic.size()) {
    throw McapError(after + kMagic.size(), std::to_string(size - after - kMagic.size()) +
                                               " bytes after the trailing magic");
  }
}

void McapReader::check(RecordAt& r) {
  std::visit(
      [&](auto& rec) {
        using T = std::decay_t<decltype(rec)>;
        if constexpr (std::is_same_v<T, Schema>) {
          if (rec.id == 0) {
            return;  // the spec: a schema with id 0 is invalid and ignored
          }
          const auto [it, inserted] = schemas_.try_emplace(rec.id, rec);
          if (!inserted && !(it->second == rec)) {
            throw McapError(r.offset, "schema " + std::to_string(rec.id) + " redefined differently");
          }
        } else if constexpr (std::is_same_v<T, Channel>) {
          if (rec.schema_id != 0 && !schemas_.contains(rec.schema_id)) {
            throw McapError(r.offset, "channel " + std::to_string(rec.id) + " refers to schema " +
                                          std::to_string(rec.schema_id) + ", which no earlier Schema record defines");
          }
          const auto [it, inserted] = channels_.try_emplace(rec.id, rec);
          if (!inserted && !(it->second == rec)) {
            throw McapError(r.offset, "channel " + std::to_string(rec.id) + " redefined differently");
          }
        } else if constexpr (std::is_same_v<T, Message>) {
          if (!channels_.contains(rec.channel_id)) {
            throw McapError(r.offset, "message on channel " + std::to_string(rec.channel_id) +
                                          ", which no earlier Channel record defines");
          }
        } else if constexpr (std::is_same_v<T, Attachment>) {
          if (rec.crc != 0 && attachment_crc(rec) != rec.crc) {
            throw McapError(r.offset, "attachment " + rec.name + ": CRC mismatch (data damaged)");
          }
        } else if constexpr (std::is_same_v<T, Chunk>) {
          unpack_chunk(rec, r.offset);
        }
      },
      r.record);
}

void McapReader::unpack_chunk(const Chunk& chunk, std::uint64_t chunk_offset) {
  Bytes storage;
  const std::span<const std::uint8_t> records = chunk_records(chunk, chunk_offset, storage);
  const bool compressed = !chunk.compression.empty();
  std::deque<RecordAt> inner;
  for_each_chunk_record(chunk, chunk_offset, records, [&](RecordAt&& r) {
    const std::uint8_t o = opcode_of(r.record);
    if (!allowed_in_chunk(o)) {
      throw McapError(r.offset, "record " + hex(o) + " is not allowed inside a chunk");
    }
    if (const auto* m = std::get_if<Message>(&r.record);
        m != nullptr && (m->log_time_ns < chunk.message_start_time_ns || m->log_time_ns > chunk.message_end_time_ns)) {
      throw McapError(r.offset, "message log time " + std::to_string(m->log_time_ns) +
                                    " outside its chunk's time range");
    }
    r.in_chunk = true;
    check(r);
    if (compressed) {
      r.offset = chunk_offset;
      r.compressed = true;
    }
    inner.push_back(std::move(r));
  });
  pending_ = std::move(inner);
}

std::optional<Summary> McapReader::read_summary() const {
  const std::uint64_t size = status_.file_size;
  constexpr std::uint64_t kFooterRecord = kRecordPrefixBytes + 20;
  if (size < kMagic.size() + kFooterRecord + kMagic.size()) {
    return std::nullopt;
  }
  const std::uint64_t footer_at = size - kMagic.size() - kFooterRecord;
  const Bytes tail = read_at(footer_at, kFooterRecord + kMagic.size());
  if (!std::equal(kMagic.begin(), kMagic.end(), tail.begin() + static_cast<std::ptrdiff_t>(kFooterRecord))) {
    return std::nullopt;  // never closed
  }
  if (tail[0] != op(Opcode::footer) || get_le(tail, 1, 8) != 20) {
    throw McapError(footer_at, "the trailing magic is not preceded by a Footer record");
  }
  Summary s;
  s.footer = std::get<Footer>(decode_record(tail[0], std::span(tail).subspan(kRecordPrefixBytes, 20),
                                            footer_at + kRecordPrefixBytes));
  const Footer& f = s.footer;
  if (f.summary_start == 0) {
    return std::nullopt;
  }
  if (f.summary_start < kMagic.size() || f.summary_start > footer_at) {
    throw McapError(footer_at, "Footer summary_start " + std::to_string(f.summary_start) + " outside the file");
  }
  if (f.summary_offset_start != 0 && (f.summary_offset_start < f.summary_start || f.summary_offset_start > footer_at)) {
    throw McapError(footer_at, "Footer summary_offset_start " + std::to_string(f.summary_offset_start) +
                                   " outside the summary");
  }
  const Bytes summary = read_at(f.summary_start, footer_at - f.summary_start);
  if (f.summary_crc != 0) {
    Crc32 crc;
    crc.update(summary);
    crc.update(std::span(tail).first(kRecordPrefixBytes + 16));
    if (crc.value() != f.summary_crc) {
      throw McapError(f.summary_start, "summary CRC mismatch");
    }
  }
  for_each_record(summary, f.summary_start, [&](RecordAt&& r) {
    const std::uint8_t o = opcode_of(r.record);
    if (!allowed_in_summary(o)) {
      throw McapError(r.offset, "record " + hex(o) + " is not allowed in the summary section");
    }
    std::visit(
        [&](auto& rec) {
          using T = std::decay_t<decltype(rec)>;
          if constexpr (std::is_same_v<T, Schema>) {
            if (rec.id != 0) {
              s.schemas.insert_or_assign(rec.id, std::move(rec));
            }
          } else if constexpr (std::is_same_v<T, Channel>) {
            if (rec.schema_id != 0 && !s.schemas.contains(rec.schema_id)) {
              throw McapError(r.offset, "summary channel " + std::to_string(rec.id) + " refers to schema " +
                                            std::to_string(rec.schema_id) + " missing from the summary");
            }
            s.channels.insert_or_assign(rec.id, std::move(rec));
          } else if constexpr (std::is_same_v<T, ChunkIndex>) {
            if (rec.chunk_start_offset >= size || rec.chunk_length > size - rec.chunk_start_offset) {
              throw McapError(r.offset, "chunk index points outside the file");
            }
            s.chunk_indexes.push_back(std::move(rec));
          } else if constexpr (std::is_same_v<T, MetadataIndex>) {
            s.metadata_indexes.push_back(std::move(rec));
          } else if constexpr (std::is_same_v<T, AttachmentIndex>) {
            if (rec.offset >= size || rec.length > size - rec.offset) {
              throw McapError(r.offset, "attachment index points outside the file");
            }
            s.attachment_indexes.push_back(std::move(rec));
          } else if constexpr (std::is_same_v<T, Statistics>) {
            if (s.statistics) {
              throw McapError(r.offset, "a second Statistics record");
            }
            s.statistics = std::move(rec);
          } else if constexpr (std::is_same_v<T, SummaryOffset>) {
            if (rec.group_start < f.summary_start || rec.group_start > footer_at ||
                rec.group_length > footer_at - rec.group_start) {
              throw McapError(r.offset, "summary offset points outside the summary");
            }
            s.summary_offsets.push_back(std::move(rec));
          }
        },
        r.record);
  });
  for (const ChunkIndex& ci : s.chunk_indexes) {
    for (const auto& [channel_id, offset] : ci.message_index_offsets) {
      if (!s.channels.contains(channel_id)) {
        throw McapError(f.summary_start, "chunk index names channel " + std::to_string(channel_id) +
                                             " missing from the summary");
      }
    }
  }
  return s;
}

std::vector<Message> McapReader::read_chunk_messages(const ChunkIndex& index) const {
  const std::uint64_t size = status_.file_size;
  const std::uint64_t at = index.chunk_start_offset;
  if (at >= size || index.chunk_length > size - at || index.chunk_length < kRecordPrefixBytes) {
    throw McapError(at, "chunk index points outside the file");
  }
  const Bytes b = read_at(at, index.chunk_length);
  if (b[0] != op(Opcode::chunk) || get_le(b, 1, 8) != index.chunk_length - kRecordPrefixBytes) {
    throw McapError(at, "chunk index does not point at a Chunk record of its chunk_length");
  }
  const Chunk c =
      std::get<Chunk>(decode_record(b[0], std::span(b).subspan(kRecordPrefixBytes), at + kRecordPrefixBytes));
  Bytes storage;
  const std::span<const std::uint8_t> records = chunk_records(c, at, storage);
  std::vector<Message> messages;
  for_each_chunk_record(c, at, records, [&](RecordAt&& r) {
    if (auto* m = std::get_if<Message>(&r.record)) {
      messages.push_back(std::move(*m));
    }
  });
  return messages;
}

Metadata McapReader::read_metadata(const MetadataIndex& index) const {
  const std::uint64_t size = status_.file_size;
  if (index.offset >= size || index.length > size - index.offset || index.length < kRecordPrefixBytes) {
    throw McapError(index.offset, "metadata index points outside the file");
  }
  const Bytes b = read_at(index.offset, index.length);
  if (b[0] != op(Opcode::metadata) || get_le(b, 1, 8) != index.length - kRecordPrefixBytes) {
    throw McapError(index.offset, "metadata index does not point at a Metadata record of its length");
  }
  return std::get<Metadata>(
      decode_record(b[0], std::span(b).subspan(kRecordPrefixBytes), index.offset + kRecordPrefixBytes));
}

void gather(FileContents& out, Record&& record) {
  std::visit(
      [&](auto& rec) {
        using T = std::decay_t<decltype(rec)>;
        if constexpr (std::is_same_v<T, Header>) {
          out.header = std::move(rec);
        } else if constexpr (std::is_same_v<T, Schema>) {
          if (rec.id != 0) {
            out.schemas.try_emplace(rec.id, std::move(rec));
          }
        } else if constexpr (std::is_same_v<T, Channel>) {
          out.channels.try_emplace(rec.id, std::move(rec));
        } else if constexpr (std::is_same_v<T, Message>) {
          out.messages.push_back(std::move(rec));
        } else if constexpr (std::is_same_v<T, Metadata>) {
          out.metadata.push_back(std::move(rec));
        } else if constexpr (std::is_same_v<T, Attachment>) {
          out.attachments.push_back(std::move(rec));
        } else if constexpr (std::is_same_v<T, Statistics>) {
          out.statistics = std::move(rec);
        } else if constexpr (std::is_same_v<T, Chunk>) {
          ++out.chunk_count;
        }
      },
      record);
}

FileContents read_file(const std::filesystem::path& path, ReadMode mode) {
  McapReader reader(path, mode);
  FileContents out;
  while (std::optional<RecordAt> r = reader.next()) {
    gather(out, std::move(r->record));
  }
  out.status = reader.status();
  return out;
}

}  // namespace qvsim::mcap
