#pragma once
// The JSON files qvsim writes and reads: the services' summaries (DIR/<service>.json), the run's
// summary.json and control.json (docs/services.md). nlohmann-json, with members kept in the order
// they are set (ordered_json): a summary reads top-down as the run went.
//
// Numbers are written in their shortest round-trip form; a non-finite double becomes null (JSON
// has no NaN); text that is not valid UTF-8 (a foreign error message) is written with U+FFFD in
// place of the bad bytes, never refused.
//
//   core::Json j;
//   j["ticks"] = 30001;
//   j["truth_sha256"] = digest;
//   core::write_json_file(out_dir, "dynamics", j);   // out_dir/dynamics.json
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace qvsim::core {

using Json = nlohmann::ordered_json;

/// `object` as one line of JSON text.
std::string json_text(const Json& object);

/// Writes `object` to DIR/NAME.json (creating DIR if needed); throws std::runtime_error naming the
/// file on failure.
void write_json_file(const std::string& dir, std::string_view name, const Json& object);

/// The JSON in `path`; throws std::runtime_error naming the file and the parser's reason when it
/// cannot be read or is not JSON.
Json read_json_file(const std::filesystem::path& path);

/// The JSON in `path`, or nothing when the file does not exist (a service that never ran writes
/// none); a file that exists but is not JSON still throws, naming it.
std::optional<Json> read_json_file_if_present(const std::filesystem::path& path);

}  // namespace qvsim::core
