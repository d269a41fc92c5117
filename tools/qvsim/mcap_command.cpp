#include "mcap_command.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "cli/cli_args.hpp"
#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_recover.hpp"

namespace qvsim::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFooter =
    "Exit codes: 0 done, 1 the file is damaged beyond its valid prefix (info on a cut file also says 1),\n"
    "2 bad input (flags, not an MCAP file).";

struct Flags final {
  std::optional<std::string> file;
  std::optional<std::string> out;  // recover
};

std::string where(const mcap::ScanStatus& s) {
  if (s.complete) {
    return "complete";
  }
  return fmt::format("cut: {} of {} bytes readable{}", s.valid_bytes, s.file_size,
                     s.stop ? fmt::format(" (at offset {}: {})", s.stop->offset(), s.stop->reason()) : "");
}

int info(const fs::path& file) {
  const mcap::FileContents c = mcap::read_file(file, mcap::ReadMode::tolerant);
  std::printf("%s: %s, %zu messages in %llu chunks\n", file.c_str(), where(c.status).c_str(), c.messages.size(),
              static_cast<unsigned long long>(c.chunk_count));
  struct Range final {
    std::uint64_t count = 0, first = 0, last = 0;
  };
  std::map<mcap::ChannelId, Range> ranges;
  for (const mcap::Message& m : c.messages) {
    Range& r = ranges[m.channel_id];
    r.first = r.count == 0 ? m.log_time_ns : std::min(r.first, m.log_time_ns);
    r.last = std::max(r.last, m.log_time_ns);
    ++r.count;
  }
  for (const auto& [id, channel] : c.channels) {
    const Range r = ranges[id];
    const auto schema = c.schemas.find(channel.schema_id);
    std::printf("  %-26s %-26s %8llu messages  %8.3f s\n", channel.topic.c_str(),
                schema == c.schemas.end() ? "-" : schema->second.name.c_str(),
                static_cast<unsigned long long>(r.count), r.count > 1 ? static_cast<double>(r.last - r.first) / 1e9 : 0.0);
  }
  for (const mcap::Metadata& m : c.metadata) {
    std::printf("  metadata %s (%zu keys)\n", m.name.c_str(), m.metadata.size());
  }
  return c.status.complete ? kExitOk : kExitFailed;
}

int recover(const fs::path& file, const fs::path& out) {
  const mcap::RecoverResult r = mcap::recover(file, out);
  std::printf("%s -> %s: kept %llu messages in %llu chunks, %llu schemas, %llu channels, %llu metadata; "
              "dropped %llu bytes%s\n",
              file.c_str(), out.c_str(), static_cast<unsigned long long>(r.messages_kept),
              static_cast<unsigned long long>(r.chunks_kept), static_cast<unsigned long long>(r.schemas_kept),
              static_cast<unsigned long long>(r.channels_kept), static_cast<unsigned long long>(r.metadata_kept),
              static_cast<unsigned long long>(r.bytes_dropped),
              r.input_complete ? " (the input was complete already)"
              : r.stop        ? fmt::format(" (the input ended at offset {}: {})", r.stop->offset(), r.stop->reason()).c_str()
                              : "");
  return kExitOk;
}

int run(const Flags& flags, bool info_asked) {
  const char* verb = info_asked ? "info" : "recover";
  const fs::path file = *flags.file;
  try {
    if (info_asked) {
      return info(file);
    }
    fs::path out = flags.out.value_or("");
    if (out.empty()) {
      out = file;
      out.replace_extension(".recovered.mcap");
    }
    return recover(file, out);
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
  Command info_app = add_command(app, "info", "what a recording holds: complete or cut, channels, metadata");
  add_text(info_app, "FILE.mcap", flags->file, "", "the recording").required();
  Command recover_app = add_command(app, "recover", "rewrite a recording cut short as a complete file");
  add_text(recover_app, "FILE.mcap", flags->file, "", "the recording").required();
  add_text(recover_app, "--out", flags->out, "FILE", "the recovered file (default: FILE with .recovered.mcap)");
  return {app, [flags, info_app] { return run(*flags, info_app.parsed()); }};
}

}  // namespace qvsim::cli
