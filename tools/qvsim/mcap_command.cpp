#include "mcap_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "cli/cli_args.hpp"
#include "core/json_file.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_recover.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFooter =
    "Exit codes: 0 done (recover: everything kept), 1 the file is damaged beyond its valid prefix (info),\n"
    "or recover had to drop something (it says what), 2 bad input (flags, not an MCAP file).";

struct Flags final {
  std::optional<std::string> file;
  bool json = false;                     // info
  std::optional<std::string> out;        // recover
  std::optional<std::string> compression;  // recover
};

// ---- info -----------------------------------------------------------------------------------

struct ChannelCount final {
  std::uint64_t messages = 0, first_ns = 0, last_ns = 0;
};

struct ChunkSizes final {
  std::uint64_t count = 0, compressed_bytes = 0, uncompressed_bytes = 0;
};

/// What one tolerant linear scan finds in a file.
struct Inventory final {
  std::optional<mcap::Header> header;
  std::map<mcap::SchemaId, mcap::Schema> schemas;
  std::map<mcap::ChannelId, mcap::Channel> channels;
  std::map<mcap::ChannelId, ChannelCount> counts;
  std::uint64_t messages = 0;
  std::map<std::string, ChunkSizes> chunks;  ///< by compression, "none" spelled out
  std::vector<mcap::Metadata> metadata;
  std::vector<mcap::Attachment> attachments;
  std::optional<mcap::Statistics> statistics;
  mcap::ScanStatus status;
};

Inventory scan(const fs::path& file) {
  mcap::McapReader reader(file, mcap::ReadMode::tolerant);
  Inventory inv;
  while (std::optional<mcap::RecordAt> r = reader.next()) {
    std::visit(
        [&](auto& rec) {
          using T = std::decay_t<decltype(rec)>;
          if constexpr (std::is_same_v<T, mcap::Header>) {
            inv.header = std::move(rec);
          } else if constexpr (std::is_same_v<T, mcap::Schema>) {
            if (rec.id != 0) {
              inv.schemas.try_emplace(rec.id, std::move(rec));
            }
          } else if constexpr (std::is_same_v<T, mcap::Channel>) {
            inv.channels.try_emplace(rec.id, std::move(rec));
          } else if constexpr (std::is_same_v<T, mcap::Message>) {
            ChannelCount& c = inv.counts[rec.channel_id];
            c.first_ns = c.messages == 0 ? rec.log_time_ns : std::min(c.first_ns, rec.log_time_ns);
            c.last_ns = std::max(c.last_ns, rec.log_time_ns);
            ++c.messages;
            ++inv.messages;
          } else if constexpr (std::is_same_v<T, mcap::Chunk>) {
            ChunkSizes& c = inv.chunks[rec.compression.empty() ? "none" : rec.compression];
            ++c.count;
            c.compressed_bytes += rec.records.size();
            c.uncompressed_bytes += rec.uncompressed_size;
          } else if constexpr (std::is_same_v<T, mcap::Metadata>) {
            inv.metadata.push_back(std::move(rec));
          } else if constexpr (std::is_same_v<T, mcap::Attachment>) {
            inv.attachments.push_back(std::move(rec));
          } else if constexpr (std::is_same_v<T, mcap::Statistics>) {
            inv.statistics = std::move(rec);
          }
        },
        r->record);
  }
  inv.status = reader.status();
  return inv;
}

std::string schema_name(const Inventory& inv, mcap::SchemaId id) {
  const auto it = inv.schemas.find(id);
  return it == inv.schemas.end() ? "" : it->second.name;
}

std::string opcode_hex(std::uint8_t opcode) { return fmt::format("0x{:02X}", opcode); }

std::string skipped_text(const std::map<std::uint8_t, std::uint64_t>& records) {
  std::string out;
  for (const auto& [opcode, n] : records) {
    out += fmt::format("{}{} x {}", out.empty() ? "" : ", ", n, opcode_hex(opcode));
  }
  return out;
}

std::string where(const mcap::ScanStatus& s) {
  if (s.complete) {
    return "complete";
  }
  return fmt::format("cut: {} of {} bytes readable{}", s.valid_bytes, s.file_size,
                     s.stop ? fmt::format(" (at offset {}: {})", s.stop->offset(), s.stop->reason()) : "");
}

void print_text(const fs::path& file, const Inventory& inv) {
  std::uint64_t chunks = 0;
  for (const auto& [name, c] : inv.chunks) {
    chunks += c.count;
  }
  std::printf("%s: %s, %llu messages in %llu chunks\n", file.c_str(), where(inv.status).c_str(),
              static_cast<unsigned long long>(inv.messages), static_cast<unsigned long long>(chunks));
  for (const auto& [id, channel] : inv.channels) {
    const auto count = inv.counts.find(id);
    const ChannelCount c = count == inv.counts.end() ? ChannelCount{} : count->second;
    const std::string schema = schema_name(inv, channel.schema_id);
    std::printf("  %-26s %-26s %8llu messages  %8.3f s\n", channel.topic.c_str(), schema.empty() ? "-" : schema.c_str(),
                static_cast<unsigned long long>(c.messages),
                c.messages > 1 ? static_cast<double>(c.last_ns - c.first_ns) / 1e9 : 0.0);
  }
  for (const auto& [name, c] : inv.chunks) {
    std::printf("  chunks %-5s %6llu: %llu bytes stored, %llu uncompressed\n", name.c_str(),
                static_cast<unsigned long long>(c.count), static_cast<unsigned long long>(c.compressed_bytes),
                static_cast<unsigned long long>(c.uncompressed_bytes));
  }
  for (const mcap::Metadata& m : inv.metadata) {
    std::printf("  metadata %s (%zu keys)\n", m.name.c_str(), m.metadata.size());
  }
  for (const mcap::Attachment& a : inv.attachments) {
    std::printf("  attachment %s (%s, %zu bytes)\n", a.name.c_str(), a.media_type.c_str(), a.data.size());
  }
  if (!inv.status.skipped_records.empty()) {
    std::printf("  skipped records of unknown opcodes: %s\n", skipped_text(inv.status.skipped_records).c_str());
  }
}

core::Json statistics_json(const mcap::Statistics& s) {
  core::Json counts = core::Json::object();
  for (const auto& [id, n] : s.channel_message_counts) {
    counts[std::to_string(id)] = n;
  }
  return {{"message_count", s.message_count},
          {"schema_count", s.schema_count},
          {"channel_count", s.channel_count},
          {"attachment_count", s.attachment_count},
          {"metadata_count", s.metadata_count},
          {"chunk_count", s.chunk_count},
          {"message_start_time_ns", s.message_start_time_ns},
          {"message_end_time_ns", s.message_end_time_ns},
          {"channel_message_counts", counts}};
}

core::Json inventory_json(const fs::path& file, const Inventory& inv) {
  core::Json j = core::Json::object();
  j["file"] = file.string();
  j["header"] = inv.header ? core::Json{{"profile", inv.header->profile}, {"library", inv.header->library}}
                           : core::Json(nullptr);
  core::Json schemas = core::Json::array();
  for (const auto& [id, s] : inv.schemas) {
    schemas.push_back({{"id", id}, {"name", s.name}, {"encoding", s.encoding}, {"bytes", s.data.size()}});
  }
  j["schemas"] = schemas;
  core::Json channels = core::Json::array();
  for (const auto& [id, c] : inv.channels) {
    const auto count = inv.counts.find(id);
    const ChannelCount n = count == inv.counts.end() ? ChannelCount{} : count->second;
    const std::string schema = schema_name(inv, c.schema_id);
    channels.push_back({{"id", id},
                        {"topic", c.topic},
                        {"message_encoding", c.message_encoding},
                        {"schema_id", c.schema_id},
                        {"schema", schema.empty() ? core::Json(nullptr) : core::Json(schema)},
                        {"messages", n.messages},
                        {"first_log_time_ns", n.first_ns},
                        {"last_log_time_ns", n.last_ns}});
  }
  j["channels"] = channels;
  j["messages"] = inv.messages;
  j["statistics"] = inv.statistics ? statistics_json(*inv.statistics) : core::Json(nullptr);
  core::Json chunks = core::Json::object();
  for (const auto& [name, c] : inv.chunks) {
    chunks[name] = {{"count", c.count}, {"compressed_bytes", c.compressed_bytes}, {"uncompressed_bytes", c.uncompressed_bytes}};
  }
  j["chunks"] = chunks;
  core::Json attachments = core::Json::array();
  for (const mcap::Attachment& a : inv.attachments) {
    attachments.push_back({{"name", a.name}, {"media_type", a.media_type}, {"bytes", a.data.size()}});
  }
  j["attachments"] = attachments;
  core::Json metadata = core::Json::array();
  for (const mcap::Metadata& m : inv.metadata) {
    metadata.push_back(m.name);
  }
  j["metadata"] = metadata;
  const mcap::ScanStatus& s = inv.status;
  core::Json skipped = core::Json::object();
  for (const auto& [opcode, n] : s.skipped_records) {
    skipped[opcode_hex(opcode)] = n;
  }
  j["scan"] = {{"complete", s.complete},
               {"file_bytes", s.file_size},
               {"valid_bytes", s.valid_bytes},
               {"unreadable_bytes", s.unreadable_bytes()},
               {"stop", s.stop ? core::Json{{"offset", s.stop->offset()}, {"reason", s.stop->reason()}} : core::Json(nullptr)},
               {"skipped_records", skipped}};
  return j;
}

int info(const fs::path& file, bool json) {
  const Inventory inv = scan(file);
  if (json) {
    std::printf("%s\n", inventory_json(file, inv).dump(2).c_str());
  } else {
    print_text(file, inv);
  }
  return inv.status.complete ? kExitOk : kExitFailed;
}

// ---- recover --------------------------------------------------------------------------------

mcap::Compression output_compression(const std::optional<std::string>& flag) {
  const std::string name = flag.value_or("zstd");
  if (name == "none") {
    return mcap::Compression::none;
  }
  const std::optional<mcap::Compression> c = name.empty() ? std::nullopt : mcap::compression_from_name(name);
  if (!c) {
    throw UsageError("--compression", "expected none, zstd or lz4, got '" + name + "'");
  }
  return *c;
}

std::string chunks_text(const std::map<std::string, std::uint64_t>& chunks) {
  std::string out;
  for (const auto& [name, n] : chunks) {
    out += fmt::format("{}{} {}", out.empty() ? "" : ", ", n, name.empty() ? "uncompressed" : name);
  }
  return out.empty() ? "none" : out;
}

int recover(const fs::path& file, const fs::path& out, mcap::Compression compression) {
  mcap::WriterOptions options;
  options.compression = compression;
  const mcap::RecoverResult r = mcap::recover(file, out, options);
  std::printf("%s -> %s: kept %llu messages in %llu chunks (input chunks: %s; written %s), %llu schemas, "
              "%llu channels, %llu metadata, %llu attachments\n",
              file.c_str(), out.c_str(), static_cast<unsigned long long>(r.messages_kept),
              static_cast<unsigned long long>(r.chunks_kept), chunks_text(r.input_chunks).c_str(),
              compression == mcap::Compression::none
                  ? "uncompressed"
                  : (std::string(mcap::compression_name(compression)) + "-compressed").c_str(),
              static_cast<unsigned long long>(r.schemas_kept), static_cast<unsigned long long>(r.channels_kept),
              static_cast<unsigned long long>(r.metadata_kept), static_cast<unsigned long long>(r.attachments_kept));
  if (r.kept_everything()) {
    std::printf("%s: nothing dropped%s\n", file.c_str(),
                r.input_complete ? " (the input was complete)" : " (the input ended after a complete record)");
    return kExitOk;
  }
  std::uint64_t records = 0;
  for (const auto& [opcode, n] : r.records_dropped) {
    records += n;
  }
  std::fprintf(stderr, "qvsim mcap recover: %s: dropped %llu bytes after the valid prefix%s and %llu records%s\n",
               file.c_str(), static_cast<unsigned long long>(r.bytes_dropped),
               r.stop ? fmt::format(" (at offset {}: {})", r.stop->offset(), r.stop->reason()).c_str() : "",
               static_cast<unsigned long long>(records),
               records == 0 ? "" : (" of unknown opcodes (" + skipped_text(r.records_dropped) + ")").c_str());
  return kExitFailed;
}

int run(const Flags& flags, bool info_asked) {
  const char* verb = info_asked ? "info" : "recover";
  const fs::path file = *flags.file;
  try {
    if (info_asked) {
      return info(file, flags.json);
    }
    const mcap::Compression compression = output_compression(flags.compression);
    fs::path out = flags.out.value_or("");
    if (out.empty()) {
      out = file;
      out.replace_extension(".recovered.mcap");
    }
    return recover(file, out, compression);
  } catch (const UsageError&) {
    throw;
  } catch (const mcap::McapError& e) {
    std::fprintf(stderr, "qvsim mcap %s: %s: %s\n", verb, file.c_str(), e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "qvsim mcap %s: %s\n", verb, e.what());
    return kExitBadInput;
  }
}

}  // namespace

Verb add_mcap_command(Command qvsim) {
  Command app = add_command(qvsim, "mcap", "inspect or recover a recording: mcap info FILE | mcap recover FILE");
  app.footer(kFooter);
  app.require_subcommand();
  const auto flags = std::make_shared<Flags>();
  Command info_app = add_command(app, "info", "what a recording holds: complete or cut, channels, chunks, metadata");
  add_text(info_app, "FILE.mcap", flags->file, "", "the recording").required();
  add_switch(info_app, "--json", flags->json, "print it as one JSON object (docs/recording.md lists the keys)");
  Command recover_app = add_command(app, "recover", "rewrite a recording cut short as a complete file");
  add_text(recover_app, "FILE.mcap", flags->file, "", "the recording").required();
  add_text(recover_app, "--out", flags->out, "FILE", "the recovered file (default: FILE with .recovered.mcap)");
  add_text(recover_app, "--compression", flags->compression, "none|zstd|lz4",
           "chunk compression of the recovered file (default zstd, as the recorder writes)");
  return {app, [flags, info_app] { return run(*flags, info_app.parsed()); }};
}

}  // namespace qvsim::cli
