#include "core/yaml_config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>
#include <utility>

#include <yaml-cpp/depthguard.h>

namespace qvsim::core {
namespace {

// yaml-cpp marks are 0-based and -1 when unknown (e.g. an empty document).
int line_of(const YAML::Mark& mark) { return mark.is_null() ? 1 : mark.line + 1; }

std::string describe(const YAML::Node& value) {
  switch (value.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + value.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "an undefined node";
}

std::string join(std::span<const std::string_view> items, std::string_view separator) {
  std::string out;
  for (std::string_view item : items) {
    if (!out.empty()) {
      out += separator;
    }
    out += item;
  }
  return out;
}

// yaml-cpp stops a hostile nesting ([[[[...) before it overflows the stack, but says "bad file".
std::string nesting_error(const std::string& source, const YAML::DeepRecursion& e) {
  return source + ":" + std::to_string(line_of(e.mark)) + ": YAML nesting deeper than " + std::to_string(e.depth() - 1) +
         " levels (no qvsim setting nests more than a few)";
}

std::string lengths_text(std::initializer_list<std::size_t> lengths) {
  std::string out;
  for (std::size_t n : lengths) {
    if (!out.empty()) {
      out += " or ";
    }
    out += std::to_string(n);
  }
  return out;
}

}  // namespace

ConfigMap::ConfigMap(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {}

ConfigMap ConfigMap::from_root(const YAML::Node& root, const std::string& source) {
  if (!root.IsMap()) {
    const std::string what = root.IsNull() ? "the document is empty" : "the document is " + describe(root);
    throw ConfigError(source + ":" + std::to_string(line_of(root.Mark())) + ": " + what +
                      "; expected a mapping of keys");
  }
  return ConfigMap(root, source, "");
}

ConfigMap ConfigMap::load_file(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open the file");
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(nesting_error(path, e));
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(line_of(e.mark)) + ": YAML syntax error: " + e.msg);
  }
  return from_root(root, path);
}

ConfigMap ConfigMap::parse(const std::string& text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    throw ConfigError(nesting_error(source_name, e));
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ":" + std::to_string(line_of(e.mark)) + ": YAML syntax error: " + e.msg);
  }
  return from_root(root, source_name);
}

std::string ConfigMap::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

void ConfigMap::fail_at(const YAML::Mark& mark, const std::string& path, const std::string& reason) const {
  throw ConfigError(source_ + ":" + std::to_string(line_of(mark)) + ": key '" + path + "': " + reason);
}

void ConfigMap::fail(std::string_view key, const std::string& reason) const {
  const std::optional<YAML::Node> value = find(key);
  fail_at(value ? value->Mark() : node_.Mark(), key_path(key), reason);
}

std::optional<YAML::Node> ConfigMap::find(std::string_view key) const {
  for (const auto& entry : node_) {
    if (entry.first.IsScalar() && entry.first.Scalar() == key) {
      return entry.second;
    }
  }
  return std::nullopt;
}

YAML::Node ConfigMap::require(std::string_view key) const {
  std::optional<YAML::Node> value = find(key);
  if (!value) {
    fail_at(node_.Mark(), key_path(key), "required key is missing");
  }
  return *value;
}

void ConfigMap::allow_only(std::span<const std::string_view> allowed) const {
  std::vector<std::string> seen;
  for (const auto& entry : node_) {
    const YAML::Node key = entry.first;
    if (!key.IsScalar()) {
      fail_at(key.Mark(), path_.empty() ? "?" : path_ + ".?", "keys must be plain names, got " + describe(key));
    }
    const std::string& name = key.Scalar();
    bool known = false;
    for (std::string_view a : allowed) {
      known = known || a == name;
    }
    if (!known) {
      fail_at(key.Mark(), key_path(name), "unknown key (allowed here: " + join(allowed, ", ") + ")");
    }
    for (const std::string& s : seen) {
      if (s == name) {
        fail_at(key.Mark(), key_path(name), "key given twice");
      }
    }
    seen.push_back(name);
  }
}

bool ConfigMap::contains(std::string_view key) const { return find(key).has_value(); }

bool ConfigMap::holds_sequence(std::string_view key) const {
  const std::optional<YAML::Node> value = find(key);
  return value && value->IsSequence();
}

bool ConfigMap::holds_map(std::string_view key) const {
  const std::optional<YAML::Node> value = find(key);
  return value && value->IsMap();
}

std::vector<std::string> ConfigMap::keys() const {
  std::vector<std::string> names;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) {
      fail_at(entry.first.Mark(), path_.empty() ? "?" : path_ + ".?", "names must be plain, got " + describe(entry.first));
    }
    const std::string& name = entry.first.Scalar();
    if (std::find(names.begin(), names.end(), name) != names.end()) {
      fail_at(entry.first.Mark(), key_path(name), "name given twice");
    }
    names.push_back(name);
  }
  return names;
}

std::string ConfigMap::text(std::string_view key) const {
  const YAML::Node value = require(key);
  if (!value.IsScalar()) {
    fail_at(value.Mark(), key_path(key), "expected a plain value, got " + describe(value));
  }
  return value.Scalar();
}

std::vector<std::string> ConfigMap::texts(std::string_view key) const {
  const YAML::Node value = require(key);
  if (!value.IsSequence() || value.size() == 0) {
    fail_at(value.Mark(), key_path(key),
            "expected a non-empty list, got " + (value.IsSequence() ? std::string("an empty one") : describe(value)));
  }
  std::vector<std::string> out;
  for (const auto& item : value) {
    if (!item.IsScalar()) {
      fail_at(item.Mark(), key_path(key), "expected plain values in the list, got " + describe(item));
    }
    out.push_back(item.Scalar());
  }
  return out;
}

double ConfigMap::to_number(const YAML::Node& value, const std::string& path, Bound bound) const {
  if (!value.IsScalar()) {
    fail_at(value.Mark(), path, "expected a number, got " + describe(value));
  }
  std::string_view text = value.Scalar();
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);  // from_chars rejects the sign YAML allows
  }
  double x = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec == std::errc::result_out_of_range && end == text.data() + text.size()) {
    fail_at(value.Mark(), path, "number out of the range of a double (overflow or underflow), got " + describe(value));
  }
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
    fail_at(value.Mark(), path, "expected a number, got " + describe(value));
  }
  if (!std::isfinite(x)) {
    fail_at(value.Mark(), path, "must be a finite number, got " + describe(value));
  }
  if (bound == Bound::positive && !(x > 0.0)) {
    fail_at(value.Mark(), path, "must be > 0, got " + value.Scalar());
  }
  if (bound == Bound::non_negative && !(x >= 0.0)) {
    fail_at(value.Mark(), path, "must be >= 0, got " + value.Scalar());
  }
  return x;
}

double ConfigMap::number(std::string_view key, Bound bound) const {
  return to_number(require(key), key_path(key), bound);
}

std::optional<double> ConfigMap::optional_number(std::string_view key, Bound bound) const {
  if (!contains(key)) {
    return std::nullopt;
  }
  return number(key, bound);
}

long ConfigMap::integer(std::string_view key, long minimum) const {
  const YAML::Node value = require(key);
  const std::string path = key_path(key);
  if (!value.IsScalar()) {
    fail_at(value.Mark(), path, "expected an integer, got " + describe(value));
  }
  const std::string& text = value.Scalar();
  long n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec == std::errc::result_out_of_range && end == text.data() + text.size()) {
    fail_at(value.Mark(), path, "integer out of range, got " + describe(value));
  }
  if (ec != std::errc() || end != text.data() + text.size() || text.empty()) {
    fail_at(value.Mark(), path, "expected an integer, got " + describe(value));
  }
  if (n < minimum) {
    fail_at(value.Mark(), path, "must be >= " + std::to_string(minimum) + ", got " + text);
  }
  return n;
}

std::optional<long> ConfigMap::optional_integer(std::string_view key, long minimum) const {
  if (!contains(key)) {
    return std::nullopt;
  }
  return integer(key, minimum);
}

std::vector<double> ConfigMap::numbers(std::string_view key, std::initializer_list<std::size_t> lengths,
                                       Bound bound) const {
  const YAML::Node value = require(key);
  const std::string path = key_path(key);
  if (!value.IsSequence()) {
    fail_at(value.Mark(), path, "expected a sequence of " + lengths_text(lengths) + " numbers, got " + describe(value));
  }
  bool length_ok = false;
  for (std::size_t n : lengths) {
    length_ok = length_ok || value.size() == n;
  }
  if (!length_ok) {
    fail_at(value.Mark(), path,
            "expected " + lengths_text(lengths) + " numbers, got " + std::to_string(value.size()));
  }
  std::vector<double> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    out.push_back(to_number(value[i], path + "[" + std::to_string(i) + "]", bound));
  }
  return out;
}

std::optional<std::vector<double>> ConfigMap::optional_numbers(std::string_view key,
                                                               std::initializer_list<std::size_t> lengths,
                                                               Bound bound) const {
  if (!contains(key)) {
    return std::nullopt;
  }
  return numbers(key, lengths, bound);
}

Eigen::Vector3d ConfigMap::vector3(std::string_view key, Bound bound) const {
  const std::vector<double> v = numbers(key, {3}, bound);
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

std::optional<Eigen::Vector3d> ConfigMap::optional_vector3(std::string_view key, Bound bound) const {
  if (!contains(key)) {
    return std::nullopt;
  }
  return vector3(key, bound);
}

std::string ConfigMap::choice(std::string_view key, std::span<const std::string_view> choices) const {
  const YAML::Node value = require(key);
  if (value.IsScalar()) {
    for (std::string_view c : choices) {
      if (value.Scalar() == c) {
        return value.Scalar();
      }
    }
  }
  fail_at(value.Mark(), key_path(key), "expected one of " + join(choices, ", ") + ", got " + describe(value));
}

std::optional<std::string> ConfigMap::optional_choice(std::string_view key,
                                                      std::span<const std::string_view> choices) const {
  if (!contains(key)) {
    return std::nullopt;
  }
  return choice(key, choices);
}

ConfigMap ConfigMap::map(std::string_view key) const {
  const YAML::Node value = require(key);
  if (!value.IsMap()) {
    fail_at(value.Mark(), key_path(key), "expected a mapping of keys, got " + describe(value));
  }
  return ConfigMap(value, source_, key_path(key));
}

std::optional<ConfigMap> ConfigMap::optional_map(std::string_view key) const {
  if (!contains(key)) {
    return std::nullopt;
  }
  return map(key);
}

}  // namespace qvsim::core
