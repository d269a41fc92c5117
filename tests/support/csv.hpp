#pragma once
// A CSV file read back as RFC 4180 says (what Python's csv module reads): fields separated by
// commas, records by a line break; a quoted field may hold commas, line breaks and "" for a quote.
// The first record is the header; every record must have as many fields as the header.
#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace qvsim::test_support {

struct CsvTable final {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// Index of the column called `name`; throws if there is none.
  std::size_t column(std::string_view name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw std::out_of_range("no column " + std::string(name));
    }
    return static_cast<std::size_t>(it - header.begin());
  }
  const std::string& at(std::size_t row, std::string_view name) const { return rows.at(row).at(column(name)); }
  /// The cell as a number ("nan" reads as NaN); throws unless the whole cell is one.
  double number(std::size_t row, std::string_view name) const {
    const std::string& cell = at(row, name);
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (cell.empty() || end != cell.c_str() + cell.size()) {
      throw std::invalid_argument("not a number: '" + cell + "' in column " + std::string(name));
    }
    return x;
  }
};

inline CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot read " + path.string());
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"' && field.empty()) {
      quoted = true;
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
    } else if (c == '\n') {
      record.push_back(std::move(field));
      field.clear();
      records.push_back(std::move(record));
      record.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (quoted || !field.empty() || !record.empty()) {
    throw std::runtime_error(path.string() + ": the last record does not end with a line break");
  }
  if (records.empty()) {
    throw std::runtime_error(path.string() + ": no header");
  }
  CsvTable t{std::move(records.front()), {records.begin() + 1, records.end()}};
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r].size() != t.header.size()) {
      throw std::runtime_error(path.string() + ": record " + std::to_string(r + 1) + " has " +
                               std::to_string(t.rows[r].size()) + " fields, the header " +
                               std::to_string(t.header.size()));
    }
  }
  return t;
}

}  // namespace qvsim::test_support
