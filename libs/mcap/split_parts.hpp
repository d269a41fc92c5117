#pragma once
// A split recording (mcap_writer.hpp, "Splitting") and how it is read back as one.
//
// Names. The first part is FILE itself; part k >= 1 is FILE's stem + "_" + k in three digits +
// FILE's extension (run.mcap, run_001.mcap, run_002.mcap, ...). recording_parts(FILE) lists FILE
// and every part that follows it without a gap.
//
// PartsReader reads the parts in order as one stream of records, each part with its own
// McapReader (every check of mcap_reader.hpp applies to every part):
//   ids      every part numbers its schemas and channels itself (qvsim's writer gives every part
//            the same ids, another tool need not). A part's definition equal to one an earlier part
//            made (the same content, schema ids compared after mapping) takes that one's id,
//            preferring the same id, each at most once per part (so two equal channels on one
//            topic stay two); any other definition keeps its own id if that is still free, else
//            takes the lowest free one. Records come back with these run-wide ids (Channel.id and
//            schema_id, Schema.id, Message.channel_id), so one part reads exactly as McapReader
//            reads it;
//   repeats  a definition comes back once, at its first appearance; a later part's Metadata
//            record equal to one of an earlier part is that part's repeat and is left out; the
//            Header only of the first part;
//   left out records that hold offsets or ids of their own part (Message Index, the summary
//            section's indexes, DataEnd, Footer); statistics() combines the parts' Statistics
//            instead. A summary's Schema and Channel records are definitions like any other: one
//            the data section did not make (a channel without messages, as @mcap/core writes
//            it) comes back from there.
// Problems. Strict: the first problem of any part throws McapError, its reason starting with the
// part ("part 2 of 3 (run_001.mcap): ..."). Tolerant: the scan ends where a part's scan ends
// early, as for one file: status() counts the bytes of every part, valid_bytes those before the
// stop, the stop's reason names the part; the parts after it are not read.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "mcap/mcap_reader.hpp"

namespace qvsim::mcap {

/// The path of part `index` of the recording whose first part is `first` (index 0: `first`).
std::filesystem::path split_part_path(const std::filesystem::path& first, std::size_t index);

/// `first` and the parts after it that exist, in order, up to the first missing one.
std::vector<std::filesystem::path> recording_parts(const std::filesystem::path& first);

class PartsReader final {
 public:
  /// Opens the first part (as McapReader does: std::system_error, McapError); the others are
  /// opened when the scan reaches them. Throws std::invalid_argument for an empty list.
  explicit PartsReader(std::vector<std::filesystem::path> parts, ReadMode mode = ReadMode::strict);
  ~PartsReader();
  PartsReader(const PartsReader&) = delete;
  PartsReader& operator=(const PartsReader&) = delete;

  /// The next record of the run (offsets within its part), nullopt at the end or where a
  /// tolerant scan stopped.
  std::optional<RecordAt> next();
  /// The whole run's scan status (see the header comment), final once next() returned nullopt.
  ScanStatus status() const;
  /// The parts' Statistics combined (counts summed, per-channel counts under run-wide ids,
  /// schema, channel and metadata counts of the run), if every part read so far had one.
  std::optional<Statistics> statistics() const;

  const std::vector<std::filesystem::path>& parts() const { return parts_; }
  std::size_t part() const { return part_; }  ///< index of the part being read
  /// Bytes of the parts before the current one (a progress display adds a record's offset).
  std::uint64_t bytes_before_part() const { return bytes_before_; }
  std::uint64_t total_bytes() const { return total_bytes_; }

 private:
  bool next_part();
  bool keep(RecordAt& r);
  McapError in_part(const McapError& e) const;
  void combine_statistics(const Statistics& s);

  std::vector<std::filesystem::path> parts_;
  ReadMode mode_;
  std::unique_ptr<McapReader> reader_;
  std::size_t part_ = 0;
  std::uint64_t bytes_before_ = 0;
  std::uint64_t total_bytes_ = 0;
  bool in_summary_ = false;  ///< the current part's DataEnd was read
  bool done_ = false;
  ScanStatus finished_;      ///< the parts read to their end, combined
  std::map<SchemaId, Schema> schemas_;    ///< run-wide ids
  std::map<ChannelId, Channel> channels_;
  std::map<SchemaId, SchemaId> schema_ids_;    ///< current part's id -> run id
  std::map<ChannelId, ChannelId> channel_ids_;
  std::vector<Metadata> metadata_;        ///< returned so far
  std::vector<Metadata> repeats_left_;    ///< earlier parts' metadata the current part has not repeated yet
  std::optional<Statistics> statistics_;
  bool part_had_statistics_ = false;
  bool statistics_missing_ = false;
};

/// read_file() of a whole split recording: what a PartsReader returns, gathered, with its
/// combined status and statistics.
FileContents read_parts(const std::vector<std::filesystem::path>& parts, ReadMode mode = ReadMode::strict);

}  // namespace qvsim::mcap
