#pragma once
// A JSON object built member by member, in insertion order, for the summaries the services write
// on exit (DIR/<name>.json, docs/services.md). Numbers are written with 17 significant digits
// (round-trip exact); a non-finite double becomes null, since JSON has no NaN. Keys are not
// checked for duplicates: each summary sets each key once.
//
//   JsonObject j;
//   j.set("ticks", 30001).set("ok", true).set("truth_sha256", digest);
//   j.set("command", bus::reader_json(command_in.stats()));   // bus/stats_json.hpp
//   write_json_file(out_dir, "dynamics", j);   // out_dir/dynamics.json
#include <concepts>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace qvsim::core {

class JsonObject final {
 public:
  JsonObject& set(std::string_view key, bool value);
  JsonObject& set(std::string_view key, double value);
  template <std::integral I>
  requires(!std::same_as<I, bool>) JsonObject& set(std::string_view key, I value) {
    return set_raw(key, std::to_string(value));
  }
  JsonObject& set(std::string_view key, std::string_view value);
  JsonObject& set(std::string_view key, const char* value) { return set(key, std::string_view(value)); }
  JsonObject& set(std::string_view key, const std::string& value) { return set(key, std::string_view(value)); }
  JsonObject& set(std::string_view key, const JsonObject& value) { return set_raw(key, value.dump()); }
  /// An array of numbers.
  JsonObject& set(std::string_view key, std::span<const double> values);

  /// Appends every member of `other`, in its order.
  JsonObject& append(const JsonObject& other);

  bool empty() const { return members_.empty(); }
  /// The object as compact JSON text.
  std::string dump() const;

 private:
  JsonObject& set_raw(std::string_view key, std::string json);
  std::vector<std::pair<std::string, std::string>> members_;  // escaped key, JSON text of the value
};

/// Escapes and quotes a string for JSON.
std::string json_quote(std::string_view text);

/// Writes `object` to DIR/NAME.json (creating DIR if needed); throws std::runtime_error on failure.
void write_json_file(const std::string& dir, std::string_view name, const JsonObject& object);

}  // namespace qvsim::core
