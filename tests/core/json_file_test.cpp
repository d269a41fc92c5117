// The JSON files: members in order, escaping, round-trip numbers, null for non-finite, bad UTF-8
// replaced, and read errors that name the file.
#include "core/json_file.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <span>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::core {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  return dir;
}

TEST(JsonFile, MembersKeepTheOrderTheyWereSetInWithTheirTypes) {
  const std::vector<double> values{1.5, -2.0};
  Json j;
  j["b"] = true;
  j["s"] = "x";
  j["i"] = std::int64_t{-4};
  j["u"] = std::uint64_t{18446744073709551615u};
  j["o"]["n"] = 3;
  j["a"] = values;
  EXPECT_EQ(json_text(j), R"({"b":true,"s":"x","i":-4,"u":18446744073709551615,"o":{"n":3},"a":[1.5,-2.0]})");
}

TEST(JsonFile, EscapesTextAndWritesNullForNonFinite) {
  Json j;
  j["t"] = "a\"b\\c\nd\x01";
  j["nan"] = std::nan("");
  j["inf"] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(json_text(j), R"({"t":"a\"b\\c\nd\u0001","nan":null,"inf":null})");
}

TEST(JsonFile, TextThatIsNotUtf8IsWrittenWithReplacementCharacters) {
  Json j;
  j["error"] = std::string("bad \xff byte");
  EXPECT_EQ(json_text(j), "{\"error\":\"bad \xEF\xBF\xBD byte\"}");
}

TEST(JsonFile, NumbersRoundTrip) {
  const double x = 0.1 + 0.2;  // not the shortest decimal of 0.3: needs 17 digits
  Json j;
  j["x"] = x;
  const std::string text = json_text(j);
  EXPECT_EQ(std::strtod(text.c_str() + text.find(':') + 1, nullptr), x);
  EXPECT_EQ(Json::parse(text)["x"].get<double>(), x);
}

TEST(JsonFile, WrittenFileReadsBackEqual) {
  const fs::path dir = fresh_dir("qvsim_json_file_test");
  Json a;
  a["one"] = 1;
  a["two"]["three"] = "3";
  write_json_file((dir / "nested").string(), "svc", a);
  std::ifstream file(dir / "nested" / "svc.json");
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(), json_text(a) + "\n");
  EXPECT_EQ(read_json_file(dir / "nested" / "svc.json"), a);
  fs::remove_all(dir);
}

TEST(JsonFile, AMissingFileIsNothingAndABrokenOneIsAnErrorNamingIt) {
  const fs::path dir = fresh_dir("qvsim_json_file_broken");
  fs::create_directories(dir);
  EXPECT_FALSE(read_json_file_if_present(dir / "absent.json").has_value());
  std::ofstream(dir / "broken.json") << "{\"ticks\": 3";  // a service killed while writing
  try {
    read_json_file_if_present(dir / "broken.json");
    FAIL() << "a truncated file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("broken.json: not JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_json_file(dir / "absent.json"), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace qvsim::core
