#pragma once
// A small typed reader over yaml-cpp for qvsim's configuration files (docs/design/architecture.md,
// "Errors and bad input"): every key is declared where it is read, with its type and range; keys
// nobody declared are errors; and every error names the place, as
//
//   FILE:LINE: key 'a.b.c': reason
//
// so a user can jump straight to the offending line. LINE is 1-based (yaml-cpp's Mark is 0-based).
// A missing key is reported at the line of the mapping that should hold it.
//
// Numbers are parsed from the scalar text with std::from_chars (full consumption, so "1.5x" or
// "true" are type errors rather than silently converted) and must be finite: YAML's .inf/.nan are
// rejected, as no qvsim setting means "infinite".
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace qvsim::core {

/// A configuration file that cannot be used; what() is "FILE:LINE: key 'a.b': reason".
class ConfigError final : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Range a number must lie in (always in addition to being finite).
enum class Bound {
  any,
  positive,      ///< > 0
  non_negative,  ///< ≥ 0
};

/// One YAML mapping of a configuration file, with the file name and the dotted path of the
/// mapping, so that every accessor can name the key it failed on. A cheap value type: yaml-cpp
/// nodes share their document.
class ConfigMap final {
 public:
  /// Parses a file; its top level must be a mapping. Syntax errors become ConfigErrors.
  static ConfigMap load_file(const std::string& path);
  /// Parses text; source_name stands in for the file name in messages.
  static ConfigMap parse(const std::string& text, const std::string& source_name);

  /// Rejects a key not in `allowed`, and a key given twice (yaml-cpp would keep one silently).
  void allow_only(std::span<const std::string_view> allowed) const;
  void allow_only(std::initializer_list<std::string_view> allowed) const {
    allow_only(std::span(allowed.begin(), allowed.size()));
  }

  bool contains(std::string_view key) const;
  /// True if the key is present and holds a sequence (for settings with two spellings).
  bool holds_sequence(std::string_view key) const;
  /// True if the key is present and holds a mapping (for settings with two spellings).
  bool holds_map(std::string_view key) const;

  /// The keys of this mapping in document order (for mappings keyed by name: wheels, sensors,
  /// faults, hosts). A key that is not a plain name, or one given twice, is refused.
  std::vector<std::string> keys() const;

  /// A plain value (a scalar) as text.
  std::string text(std::string_view key) const;
  /// A non-empty sequence of plain values as text.
  std::vector<std::string> texts(std::string_view key) const;

  double number(std::string_view key, Bound bound = Bound::any) const;
  std::optional<double> optional_number(std::string_view key, Bound bound = Bound::any) const;

  long integer(std::string_view key, long minimum) const;
  std::optional<long> optional_integer(std::string_view key, long minimum) const;

  /// A sequence of numbers whose length is one of `lengths`.
  std::vector<double> numbers(std::string_view key, std::initializer_list<std::size_t> lengths,
                              Bound bound = Bound::any) const;
  std::optional<std::vector<double>> optional_numbers(std::string_view key,
                                                      std::initializer_list<std::size_t> lengths,
                                                      Bound bound = Bound::any) const;

  Eigen::Vector3d vector3(std::string_view key, Bound bound = Bound::any) const;
  std::optional<Eigen::Vector3d> optional_vector3(std::string_view key, Bound bound = Bound::any) const;

  /// A string that must be one of `choices`.
  std::string choice(std::string_view key, std::span<const std::string_view> choices) const;
  std::string choice(std::string_view key, std::initializer_list<std::string_view> choices) const {
    return choice(key, std::span(choices.begin(), choices.size()));
  }
  std::optional<std::string> optional_choice(std::string_view key, std::span<const std::string_view> choices) const;
  std::optional<std::string> optional_choice(std::string_view key,
                                             std::initializer_list<std::string_view> choices) const {
    return optional_choice(key, std::span(choices.begin(), choices.size()));
  }

  /// A nested mapping.
  ConfigMap map(std::string_view key) const;
  std::optional<ConfigMap> optional_map(std::string_view key) const;

  /// Throws ConfigError for `key` of this mapping, at the key's line if present, else the map's.
  [[noreturn]] void fail(std::string_view key, const std::string& reason) const;

  /// "a.b.key" for messages.
  std::string key_path(std::string_view key) const;
  const std::string& source() const { return source_; }

 private:
  ConfigMap(YAML::Node node, std::string source, std::string path);
  static ConfigMap from_root(const YAML::Node& root, const std::string& source);

  /// The value node of `key`, or nullopt if absent.
  std::optional<YAML::Node> find(std::string_view key) const;
  YAML::Node require(std::string_view key) const;
  [[noreturn]] void fail_at(const YAML::Mark& mark, const std::string& key_path, const std::string& reason) const;
  double to_number(const YAML::Node& value, const std::string& key_path, Bound bound) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;  // dotted path of this mapping; empty at the top level
};

}  // namespace qvsim::core
