#include "mcap/split_parts.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace qvsim::mcap {
namespace {

namespace fs = std::filesystem;

// Gives a part's definition `rec` (a Schema or Channel this part has not defined before) its
// run-wide id (see the header): an equal definition of an earlier part not yet taken in this
// part, the one with the same id first; else its own id if free, else the lowest free id from
// `lowest`. Records the mapping in `part_ids` and a new definition in `run`; true if it is new.
template <class Id, class Def, class Same>
bool to_run_id(Def& rec, Id lowest, std::map<Id, Def>& run, std::map<Id, Id>& part_ids, Same&& same) {
  const auto taken = [&](Id id) {
    return std::any_of(part_ids.begin(), part_ids.end(), [&](const auto& kv) { return kv.second == id; });
  };
  std::optional<Id> id;
  if (const auto it = run.find(rec.id); it != run.end() && same(it->second) && !taken(rec.id)) {
    id = rec.id;
  }
  for (auto it = run.begin(); !id && it != run.end(); ++it) {
    if (same(it->second) && !taken(it->first)) {
      id = it->first;
    }
  }
  const bool is_new = !id;
  if (is_new) {
    id = rec.id >= lowest && !run.contains(rec.id) ? rec.id : lowest;
    while (run.contains(*id)) {
      if (*id == std::numeric_limits<Id>::max()) {
        throw std::length_error("more than 65535 distinct schemas or channels in the parts of one recording");
      }
      ++*id;
    }
  }
  part_ids[rec.id] = *id;
  rec.id = *id;
  if (is_new) {
    run.emplace(*id, rec);
  }
  return is_new;
}

}  // namespace

fs::path split_part_path(const fs::path& first, std::size_t index) {
  if (index == 0) {
    return first;
  }
  char suffix[24];
  std::snprintf(suffix, sizeof suffix, "_%03zu", index);
  fs::path p = first;
  p.replace_filename(first.stem().string() + suffix + first.extension().string());
  return p;
}

std::vector<fs::path> recording_parts(const fs::path& first) {
  std::vector<fs::path> parts{first};
  while (fs::is_regular_file(split_part_path(first, parts.size()))) {
    parts.push_back(split_part_path(first, parts.size()));
  }
  return parts;
}

PartsReader::PartsReader(std::vector<fs::path> parts, ReadMode mode) : parts_(std::move(parts)), mode_(mode) {
  if (parts_.empty()) {
    throw std::invalid_argument("PartsReader: no files to read");
  }
  reader_ = std::make_unique<McapReader>(parts_.front(), mode_);
  for (const fs::path& p : parts_) {
    total_bytes_ += fs::file_size(p);
  }
}

PartsReader::~PartsReader() = default;

McapError PartsReader::in_part(const McapError& e) const {
  if (parts_.size() == 1) {
    return e;
  }
  return McapError(e.offset(), "part " + std::to_string(part_ + 1) + " of " + std::to_string(parts_.size()) + " (" +
                                   parts_[part_].filename().string() + "): " + e.reason());
}

std::optional<RecordAt> PartsReader::next() {
  while (!done_) {
    std::optional<RecordAt> r;
    try {
      r = reader_->next();
    } catch (const McapError& e) {
      throw in_part(e);
    }
    if (!r) {
      done_ = !next_part();
    } else if (keep(*r)) {
      return r;
    }
  }
  return std::nullopt;
}

bool PartsReader::next_part() {
  const ScanStatus s = reader_->status();
  statistics_missing_ = statistics_missing_ || !part_had_statistics_;
  finished_.valid_bytes += s.valid_bytes;
  for (const auto& [opcode, n] : s.skipped_records) {
    finished_.skipped_records[opcode] += n;
  }
  reader_.reset();
  if (s.stop) {
    finished_.stop = in_part(*s.stop);
  }
  if (!s.complete || part_ + 1 == parts_.size()) {
    finished_.complete = s.complete;
    return false;
  }
  bytes_before_ += s.file_size;
  ++part_;
  schema_ids_.clear();
  channel_ids_.clear();
  repeats_left_ = metadata_;
  in_summary_ = false;
  part_had_statistics_ = false;
  try {
    reader_ = std::make_unique<McapReader>(parts_[part_], mode_);
  } catch (const McapError& e) {
    if (mode_ == ReadMode::strict) {
      throw in_part(e);
    }
    finished_.stop = in_part(e);
    return false;
  }
  return true;
}

ScanStatus PartsReader::status() const {
  ScanStatus s = finished_;
  if (reader_) {
    const ScanStatus& current = reader_->status();
    s.valid_bytes += current.valid_bytes;
    for (const auto& [opcode, n] : current.skipped_records) {
      s.skipped_records[opcode] += n;
    }
    if (current.stop) {
      s.stop = in_part(*current.stop);
    }
  }
  s.file_size = total_bytes_;
  return s;
}

bool PartsReader::keep(RecordAt& r) {
  return std::visit(
      [&](auto& rec) -> bool {
        using T = std::decay_t<decltype(rec)>;
        if constexpr (std::is_same_v<T, Header>) {
          return part_ == 0;
        } else if constexpr (std::is_same_v<T, DataEnd>) {
          in_summary_ = true;
          return false;
        } else if constexpr (std::is_same_v<T, Statistics>) {
          if (in_summary_) {
            combine_statistics(rec);
          }
          return false;
        } else if constexpr (std::is_same_v<T, MessageIndex>) {
          return false;
        } else if constexpr (std::is_same_v<T, Schema>) {
          // In either section: a summary may define what the data section does not (another
          // writer puts a channel without messages there only).
          if (rec.id == 0) {
            return true;  // invalid and ignored (the spec); readers skip it
          }
          if (schema_ids_.contains(rec.id)) {
            return false;  // this part defined it already (identically: McapReader checked)
          }
          return to_run_id<SchemaId>(rec, 1, schemas_, schema_ids_, [&](const Schema& s) {
            return s.name == rec.name && s.encoding == rec.encoding && s.data == rec.data;
          });
        } else if constexpr (std::is_same_v<T, Channel>) {
          if (channel_ids_.contains(rec.id)) {
            return false;
          }
          if (rec.schema_id != 0) {
            rec.schema_id = schema_ids_.at(rec.schema_id);  // McapReader: defined earlier in the part
          }
          return to_run_id<ChannelId>(rec, 0, channels_, channel_ids_, [&](const Channel& c) {
            return c.schema_id == rec.schema_id && c.topic == rec.topic && c.message_encoding == rec.message_encoding &&
                   c.metadata == rec.metadata;
          });
        } else if constexpr (std::is_same_v<T, Message>) {
          rec.channel_id = channel_ids_.at(rec.channel_id);
          return true;
        } else if constexpr (std::is_same_v<T, Metadata>) {
          if (const auto it = std::find(repeats_left_.begin(), repeats_left_.end(), rec); it != repeats_left_.end()) {
            repeats_left_.erase(it);
            return false;
          }
          metadata_.push_back(rec);
          return true;
        } else {
          // Chunk, Attachment, records of unknown opcodes; in the summary section only the latter
          // (and indexes, which point into their own part).
          return !in_summary_;
        }
      },
      r.record);
}

void PartsReader::combine_statistics(const Statistics& s) {
  part_had_statistics_ = true;
  if (!statistics_) {
    statistics_.emplace();
  }
  Statistics& c = *statistics_;
  if (s.message_count > 0) {
    c.message_start_time_ns =
        c.message_count == 0 ? s.message_start_time_ns : std::min(c.message_start_time_ns, s.message_start_time_ns);
    c.message_end_time_ns = std::max(c.message_end_time_ns, s.message_end_time_ns);
  }
  c.message_count += s.message_count;
  c.attachment_count += s.attachment_count;
  c.chunk_count += s.chunk_count;
  for (const auto& [channel, n] : s.channel_message_counts) {
    const auto it = channel_ids_.find(channel);
    c.channel_message_counts[it == channel_ids_.end() ? channel : it->second] += n;
  }
}

std::optional<Statistics> PartsReader::statistics() const {
  if (!statistics_ || statistics_missing_) {
    return std::nullopt;
  }
  Statistics s = *statistics_;
  s.schema_count = static_cast<std::uint16_t>(schemas_.size());
  s.channel_count = static_cast<std::uint32_t>(channels_.size());
  s.metadata_count = static_cast<std::uint32_t>(metadata_.size());
  return s;
}

FileContents read_parts(const std::vector<fs::path>& parts, ReadMode mode) {
  PartsReader reader(parts, mode);
  FileContents out;
  while (std::optional<RecordAt> r = reader.next()) {
    gather(out, std::move(r->record));
  }
  out.status = reader.status();
  out.statistics = reader.statistics();
  return out;
}

}  // namespace qvsim::mcap
