// The summary JSON: members in order, escaping, round-trip numbers, null for non-finite.
#include "core/json_writer.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

namespace qvsim::core {
namespace {

TEST(JsonObject, WritesMembersInOrderWithTheirTypes) {
  JsonObject inner;
  inner.set("n", 3);
  const double values[] = {1.5, -2.0};
  JsonObject j;
  j.set("b", true).set("s", "x").set("i", std::int64_t{-4}).set("u", std::uint64_t{18446744073709551615u});
  j.set("o", inner).set("a", std::span<const double>(values));
  EXPECT_EQ(j.dump(), R"({"b":true,"s":"x","i":-4,"u":18446744073709551615,"o":{"n":3},"a":[1.5,-2]})");
}

TEST(JsonObject, EscapesTextAndWritesNullForNonFinite) {
  JsonObject j;
  j.set("t", "a\"b\\c\nd\x01").set("nan", std::nan("")).set("inf", std::numeric_limits<double>::infinity());
  EXPECT_EQ(j.dump(), R"({"t":"a\"b\\c\nd\u0001","nan":null,"inf":null})");
}

TEST(JsonObject, NumbersRoundTrip) {
  const double x = 0.1 + 0.2;  // not the shortest decimal: needs 17 digits
  JsonObject j;
  j.set("x", x);
  const std::string text = j.dump();
  const double back = std::strtod(text.c_str() + text.find(':') + 1, nullptr);
  EXPECT_EQ(back, x);
}

TEST(JsonObject, AppendKeepsOrderAndFileIsWritten) {
  JsonObject a;
  a.set("one", 1);
  JsonObject b;
  b.set("two", 2);
  a.append(b);
  EXPECT_EQ(a.dump(), R"({"one":1,"two":2})");
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "qvsim_json_writer_test";
  std::filesystem::remove_all(dir);
  write_json_file((dir / "nested").string(), "svc", a);
  std::ifstream file(dir / "nested" / "svc.json");
  std::stringstream text;
  text << file.rdbuf();
  EXPECT_EQ(text.str(), a.dump() + "\n");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace qvsim::core
