#include "core/json_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace qvsim::core {
namespace {

std::string number_text(double value) {
  if (!std::isfinite(value)) {
    return "null";
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

}  // namespace

std::string json_quote(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

JsonObject& JsonObject::set_raw(std::string_view key, std::string json) {
  members_.emplace_back(json_quote(key), std::move(json));
  return *this;
}

JsonObject& JsonObject::set(std::string_view key, bool value) { return set_raw(key, value ? "true" : "false"); }

JsonObject& JsonObject::set(std::string_view key, double value) { return set_raw(key, number_text(value)); }

JsonObject& JsonObject::set(std::string_view key, std::string_view value) { return set_raw(key, json_quote(value)); }

JsonObject& JsonObject::set(std::string_view key, std::span<const double> values) {
  std::string json = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) {
      json += ',';
    }
    json += number_text(values[i]);
  }
  json += ']';
  return set_raw(key, std::move(json));
}

JsonObject& JsonObject::append(const JsonObject& other) {
  members_.insert(members_.end(), other.members_.begin(), other.members_.end());
  return *this;
}

std::string JsonObject::dump() const {
  std::string out = "{";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (i > 0) {
      out += ',';
    }
    out += members_[i].first;
    out += ':';
    out += members_[i].second;
  }
  out += '}';
  return out;
}

void write_json_file(const std::string& dir, std::string_view name, const JsonObject& object) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path path = std::filesystem::path(dir) / (std::string(name) + ".json");
  std::ofstream file(path);
  file << object.dump() << "\n";
  if (!file) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

}  // namespace qvsim::core
