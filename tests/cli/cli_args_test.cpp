#include "cli/cli_args.hpp"

#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::cli {
namespace {

struct Flags final {
  std::optional<std::string> name;
  std::optional<double> rate;
  std::optional<long> count;
  std::optional<std::vector<double>> axis;
  bool fast = false;
};

/// parse_program of a small program; throws UsageError.
std::string parse(Flags& f, std::vector<const char*> args) {
  args.insert(args.begin(), "prog");
  return parse_program(
      "prog", "prog: a test", "the footer",
      [&](Command app) {
        add_text(app, "--name", f.name, "NAME", "a name").required();
        add_number(app, "--rate", f.rate, core::Bound::positive, "HZ", "a rate");
        add_integer(app, "--count", f.count, 1, 10, "N", "a count");
        add_numbers(app, "--axis", f.axis, {3}, "X,Y,Z", "an axis");
        add_switch(app, "--fast", f.fast, "go fast");
      },
      static_cast<int>(args.size()), args.data());
}

std::string refusal(std::vector<const char*> args) {
  Flags f;
  try {
    parse(f, std::move(args));
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(ParseProgram, ReadsEveryKindOfFlag) {
  Flags f;
  EXPECT_EQ(parse(f, {"--name=a", "--rate", "2.5", "--count", "3", "--axis", "0,0,1", "--fast"}), "");
  EXPECT_EQ(f.name, std::optional<std::string>("a"));
  EXPECT_EQ(f.rate, std::optional<double>(2.5));
  EXPECT_EQ(f.count, std::optional<long>(3));
  EXPECT_EQ(f.axis, (std::optional<std::vector<double>>({0.0, 0.0, 1.0})));
  EXPECT_TRUE(f.fast);
}

TEST(ParseProgram, GeneratesTheHelp) {
  Flags f;
  const std::string help = parse(f, {"--help"});
  for (const char* text : {"prog: a test", "--name NAME (required)", "--rate HZ", "--fast", "the footer"}) {
    EXPECT_NE(help.find(text), std::string::npos) << text << " in\n" << help;
  }
}

TEST(ParseProgram, EveryRefusalNamesTheFlagAndTheReason) {
  EXPECT_EQ(refusal({}), "--name: required");
  EXPECT_EQ(refusal({"--name", "a", "--rate", "0"}), "--rate: must be > 0, got '0'");
  EXPECT_EQ(refusal({"--name", "a", "--count", "11"}), "--count: must be <= 10, got '11'");
  EXPECT_EQ(refusal({"--name", "a", "--axis", "1,2"}), "--axis: expected 3 comma-separated numbers, got 2 in '1,2'");
  EXPECT_EQ(refusal({"--name", "a", "--bogus"}), "--bogus: unknown flag");
  EXPECT_EQ(refusal({"--name", "a", "word"}), "unexpected argument 'word'");
  EXPECT_EQ(refusal({"--name"}), "--name: missing value NAME");
  EXPECT_EQ(refusal({"--name", "--fast"}), "--name: missing value NAME");
  EXPECT_EQ(refusal({"--name", "a", "--name", "b"}), "--name: given more than once");
  EXPECT_EQ(refusal({"--name", "a", "--fast", "--fast"}), "--fast: given more than once");
}

}  // namespace
}  // namespace qvsim::cli
