#include "core/json_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace qvsim::core {

std::string json_text(const Json& object) {
  return object.dump(-1, ' ', false, Json::error_handler_t::replace);
}

void write_json_file(const std::string& dir, std::string_view name, const Json& object) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path path = std::filesystem::path(dir) / (std::string(name) + ".json");
  std::ofstream file(path);
  file << json_text(object) << "\n";
  if (!file) {
    throw std::runtime_error("cannot write " + path.string());
  }
}

Json read_json_file(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) {
    throw std::runtime_error(path.string() + ": cannot open it");
  }
  try {
    return Json::parse(file);
  } catch (const Json::parse_error& e) {
    throw std::runtime_error(path.string() + ": not JSON: " + e.what());
  }
}

std::optional<Json> read_json_file_if_present(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    return std::nullopt;
  }
  return read_json_file(path);
}

}  // namespace qvsim::core
