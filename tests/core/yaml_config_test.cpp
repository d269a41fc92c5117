// The typed YAML reader: values come through with their types and ranges checked, and every
// error names FILE:LINE, the dotted key and the reason.
#include "core/yaml_config.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::core {
namespace {

// gtest-only substring check (the suite links gtest, not gmock).
::testing::AssertionResult has_substr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// The message of the ConfigError `f` throws; fails the test if it throws nothing.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

const char* const kDoc =
    "a: 1.5\n"            // line 1
    "n: 7\n"              // line 2
    "v: [1, -2, 3e2]\n"   // line 3
    "m:\n"                // line 4
    "  name: rk4\n"       // line 5
    "  deep:\n"           // line 6
    "    x: +0.25\n";     // line 7

TEST(YamlConfig, ReadsTypedValues) {
  const ConfigMap root = ConfigMap::parse(kDoc, "doc.yaml");
  EXPECT_EQ(root.number("a"), 1.5);
  EXPECT_EQ(root.integer("n", 1), 7);
  EXPECT_EQ(root.vector3("v"), Eigen::Vector3d(1.0, -2.0, 300.0));
  const ConfigMap m = root.map("m");
  EXPECT_EQ(m.choice("name", {"vi", "rk4"}), "rk4");
  EXPECT_EQ(m.map("deep").number("x", Bound::positive), 0.25);
  EXPECT_EQ(m.map("deep").key_path("x"), "m.deep.x");
  EXPECT_FALSE(root.optional_number("absent").has_value());
  EXPECT_FALSE(root.optional_map("absent").has_value());
  EXPECT_TRUE(root.holds_sequence("v"));
  EXPECT_FALSE(root.holds_sequence("a"));
  EXPECT_NO_THROW(root.allow_only({"a", "n", "v", "m"}));
}

TEST(YamlConfig, ListsKeysInDocumentOrderAndReadsTexts) {
  const ConfigMap root = ConfigMap::parse(kDoc, "doc.yaml");
  EXPECT_EQ(root.keys(), (std::vector<std::string>{"a", "n", "v", "m"}));
  EXPECT_EQ(root.map("m").keys(), (std::vector<std::string>{"name", "deep"}));
  EXPECT_TRUE(root.holds_map("m"));
  EXPECT_FALSE(root.holds_map("v"));
  EXPECT_FALSE(root.holds_map("absent"));
  EXPECT_EQ(root.map("m").text("name"), "rk4");
  EXPECT_EQ(root.text("a"), "1.5");
  EXPECT_EQ(root.texts("v"), (std::vector<std::string>{"1", "-2", "3e2"}));
}

TEST(YamlConfig, KeysAndTextsRefuseWhatTheyCannotRead) {
  const ConfigMap twice = ConfigMap::parse("hosts:\n  h1: 1\n  h2: 2\n  h1: 3\n", "k.yaml").map("hosts");
  EXPECT_TRUE(has_substr(error_of([&] { twice.keys(); }), "k.yaml:4: key 'hosts.h1': name given twice"));
  const ConfigMap root = ConfigMap::parse("l: []\nn: [a, [b]]\nm: {x: 1}\n", "t.yaml");
  EXPECT_TRUE(has_substr(error_of([&] { root.texts("l"); }), "t.yaml:1: key 'l': expected a non-empty list, got an empty one"));
  EXPECT_TRUE(has_substr(error_of([&] { root.texts("n"); }), "key 'n': expected plain values in the list"));
  EXPECT_TRUE(has_substr(error_of([&] { root.text("m"); }), "t.yaml:3: key 'm': expected a plain value"));
  EXPECT_TRUE(has_substr(error_of([&] { root.texts("m"); }), "key 'm': expected a non-empty list"));
  EXPECT_TRUE(has_substr(error_of([&] { root.text("absent"); }), "key 'absent': required key is missing"));
}

TEST(YamlConfig, UnknownKeyNamesFileLineAndDottedKey) {
  const ConfigMap m = ConfigMap::parse(kDoc, "doc.yaml").map("m");
  const std::string msg = error_of([&] { m.map("deep").allow_only({"y"}); });
  EXPECT_TRUE(has_substr(msg, "doc.yaml:7: key 'm.deep.x': unknown key"));
  EXPECT_TRUE(has_substr(msg, "allowed here: y"));
}

TEST(YamlConfig, DuplicateKeyIsAnError) {
  const ConfigMap root = ConfigMap::parse("a: 1\nb: 2\na: 3\n", "dup.yaml");
  EXPECT_TRUE(has_substr(error_of([&] { root.allow_only({"a", "b"}); }), "dup.yaml:3: key 'a': key given twice"));
}

TEST(YamlConfig, MissingRequiredKeyPointsAtItsMapping) {
  const ConfigMap root = ConfigMap::parse(kDoc, "doc.yaml");
  EXPECT_TRUE(has_substr(error_of([&] { root.map("m").number("speed"); }), "doc.yaml:5: key 'm.speed': required key is missing"));
}

TEST(YamlConfig, TypeErrorsNameTheKeyAndWhatWasFound) {
  const ConfigMap root = ConfigMap::parse(
      "s: hello\n"
      "q: [1, 2]\n"
      "w: [1, x, 3]\n"
      "i: 1.5\n"
      "t: true\n"
      "mp: {k: 1}\n",
      "t.yaml");
  EXPECT_TRUE(has_substr(error_of([&] { root.number("s"); }), "t.yaml:1: key 's': expected a number, got 'hello'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.number("q"); }), "t.yaml:2: key 'q': expected a number, got a sequence"));
  EXPECT_TRUE(has_substr(error_of([&] { root.vector3("q"); }), "t.yaml:2: key 'q': expected 3 numbers, got 2"));
  EXPECT_TRUE(has_substr(error_of([&] { root.vector3("w"); }), "t.yaml:3: key 'w[1]': expected a number, got 'x'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.integer("i", 0); }), "t.yaml:4: key 'i': expected an integer"));
  EXPECT_TRUE(has_substr(error_of([&] { root.number("t"); }), "t.yaml:5: key 't': expected a number, got 'true'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.map("s"); }), "t.yaml:1: key 's': expected a mapping"));
  EXPECT_TRUE(has_substr(error_of([&] { root.vector3("mp"); }), "t.yaml:6: key 'mp': expected a sequence"));
  EXPECT_TRUE(has_substr(error_of([&] { root.choice("s", {"vi", "rk4"}); }), "t.yaml:1: key 's': expected one of vi, rk4, got 'hello'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.numbers("q", {3, 6}); }), "expected 3 or 6 numbers, got 2"));
}

TEST(YamlConfig, RangeChecks) {
  const ConfigMap root = ConfigMap::parse("z: 0\nneg: -1e-3\ninf: .inf\nnan: .nan\nbig: 1e999\nn: 0\n", "r.yaml");
  EXPECT_EQ(root.number("z", Bound::non_negative), 0.0);
  EXPECT_TRUE(has_substr(error_of([&] { root.number("z", Bound::positive); }), "r.yaml:1: key 'z': must be > 0"));
  EXPECT_TRUE(has_substr(error_of([&] { root.number("neg", Bound::non_negative); }), "r.yaml:2: key 'neg': must be >= 0"));
  EXPECT_TRUE(has_substr(error_of([&] { root.number("inf"); }), "r.yaml:3: key 'inf'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.number("nan"); }), "r.yaml:4: key 'nan'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.number("big"); }), "r.yaml:5: key 'big'"));
  EXPECT_TRUE(has_substr(error_of([&] { root.integer("n", 1); }), "r.yaml:6: key 'n': must be >= 1"));
  EXPECT_TRUE(has_substr(error_of([&] { root.vector3("neg"); }), "r.yaml:2"));
}

TEST(YamlConfig, SyntaxErrorsAndNonMappingDocuments) {
  EXPECT_TRUE(has_substr(error_of([] { ConfigMap::parse("a: [1, 2\nb: 3\n", "s.yaml"); }), "YAML syntax error"));
  EXPECT_TRUE(has_substr(error_of([] { ConfigMap::parse("a: [1, 2\n", "s.yaml"); }), "s.yaml:"));
  EXPECT_TRUE(has_substr(error_of([] { ConfigMap::parse("", "e.yaml"); }), "e.yaml:1: the document is empty"));
  EXPECT_TRUE(has_substr(error_of([] { ConfigMap::parse("- 1\n- 2\n", "l.yaml"); }), "expected a mapping"));
}

TEST(YamlConfig, HostileNestingIsAConfigErrorNotACrash) {
  // 3000 nested flow sequences would recurse the parser off the stack; yaml-cpp's depth guard
  // stops it, and the error says what happened instead of yaml-cpp's "bad file".
  const std::string deep = "a: " + std::string(3000, '[') + std::string(3000, ']') + "\n";
  const std::string what = error_of([&] { ConfigMap::parse(deep, "deep.yaml"); });
  EXPECT_TRUE(has_substr(what, "deep.yaml:1: YAML nesting deeper than"));
  EXPECT_FALSE(has_substr(what, "bad file"));
  // Ordinary nesting is untouched.
  EXPECT_EQ(ConfigMap::parse("a: [[[[1]]]]\n", "ok.yaml").contains("a"), true);
}

TEST(YamlConfig, NumbersBeyondADoubleOrALongSayOutOfRange) {
  const ConfigMap root = ConfigMap::parse("big: 1e999\nlong: 99999999999999999999\n", "o.yaml");
  EXPECT_TRUE(has_substr(error_of([&] { root.number("big"); }), "o.yaml:1: key 'big': number out of the range of a double"));
  EXPECT_TRUE(has_substr(error_of([&] { root.integer("long", 0); }), "o.yaml:2: key 'long': integer out of range"));
}

TEST(YamlConfig, LoadFileReportsTheRealPathAndLine) {
  char dir_template[] = "/tmp/qvsim_yaml_test_XXXXXX";
  ASSERT_NE(mkdtemp(dir_template), nullptr);
  const std::filesystem::path dir(dir_template);
  const std::filesystem::path file = dir / "cfg.yaml";
  std::ofstream(file) << "# comment\n\nouter:\n  inner: [1, 2, 3]\n  bogus: 1\n";
  const ConfigMap root = ConfigMap::load_file(file.string());
  EXPECT_EQ(root.map("outer").vector3("inner"), Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(has_substr(error_of([&] { root.map("outer").allow_only({"inner"}); }), file.string() + ":5: key 'outer.bogus': unknown key"));
  EXPECT_TRUE(has_substr(error_of([&] { ConfigMap::load_file((dir / "missing.yaml").string()); }), "missing.yaml: cannot open the file"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace qvsim::core
