// One field list for writing and reading JSON (core/json_fields.hpp), on a small type with every
// kind of member: numbers, text, a flag, an optional, Eigen vectors, a nested type, a map, a
// codec, a derived total and a nested group; and what reading does with missing, mistyped and
// out-of-range members.
#include "core/json_fields.hpp"

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace qvsim::core {
namespace {

enum class Colour { red, green };

/// A codec: the enum by name.
struct ColourCodec final {
  static Json to(Colour c) { return c == Colour::red ? "red" : "green"; }
  static bool from(const Json& in, Colour& c) {
    if (in == "red" || in == "green") {
      c = in == "red" ? Colour::red : Colour::green;
      return true;
    }
    return false;
  }
};

struct Inner final {
  std::uint64_t count = 0;
  double mean = 0.0;
};

template <FieldsOf<Inner> S, class Visit>
void fields(S& s, Visit& v) {
  v("count", s.count);
  v("mean", s.mean);
}

struct Outer final {
  std::string name;
  bool done = false;
  std::int64_t offset = 0;
  std::optional<double> started_s;
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::VectorXd wheels;
  Inner inner;
  std::map<std::string, Inner> by_topic;
  Colour colour = Colour::red;
  std::uint32_t a = 0;
  std::uint32_t b = 0;
};

template <FieldsOf<Outer> S, class Visit>
void fields(S& s, Visit& v) {
  v("name", s.name);
  v("done", s.done);
  v("offset", s.offset);
  v("started_s", s.started_s);
  v("omega", s.omega);
  v("wheels", s.wheels);
  v("inner", s.inner);
  v("by_topic", s.by_topic);
  v("colour", s.colour, ColourCodec{});
  v.derived("a_plus_b", s.a + s.b);
  v.object("parts", [&](auto& p) {
    p("a", s.a);
    p("b", s.b);
  });
}

Outer sample() {
  Outer o;
  o.name = "dynamics";
  o.done = true;
  o.offset = -7;
  o.started_s = 1.25;
  o.omega = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
  o.wheels = Eigen::Vector4d(0.1, 0.2, 0.3, 0.4);
  o.inner = Inner{42, 0.5};
  o.by_topic["qvsim/state"] = Inner{3, 1.5};
  o.by_topic["qvsim/command"] = Inner{4, 2.5};
  o.colour = Colour::green;
  o.a = 2;
  o.b = 5;
  return o;
}

TEST(JsonFields, WritesEachFieldUnderItsKeyInListOrder) {
  const Json j = write_fields(sample());
  EXPECT_EQ(j.dump(),
            R"({"name":"dynamics","done":true,"offset":-7,"started_s":1.25,"omega":[0.001,-0.002,0.003],)"
            R"("wheels":[0.1,0.2,0.3,0.4],"inner":{"count":42,"mean":0.5},)"
            R"("by_topic":{"qvsim/command":{"count":4,"mean":2.5},"qvsim/state":{"count":3,"mean":1.5}},)"
            R"("colour":"green","a_plus_b":7,"parts":{"a":2,"b":5}})");
  Outer empty = sample();
  empty.started_s.reset();
  EXPECT_FALSE(write_fields(empty).contains("started_s")) << "an empty optional is left out";
}

TEST(JsonFields, ReadsBackWhatItWrote) {
  Outer read;
  const std::vector<std::string> problems = read_fields(Json::parse(write_fields(sample()).dump()), read, "x.json");
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(write_fields(read), write_fields(sample()));
  EXPECT_EQ(read.wheels.size(), 4);
  EXPECT_EQ(read.colour, Colour::green);
  EXPECT_EQ(read.by_topic.at("qvsim/command").count, 4u);
}

TEST(JsonFields, NamesWhatItCouldNotReadAndReadsTheRest) {
  Json j = write_fields(sample());
  j["offset"] = "seven";            // text for a number
  j["done"] = 1;                    // a number for a flag
  j["inner"]["count"] = -1;         // negative for a count
  j["omega"] = Json::array({1, 2}); // two of three
  j["colour"] = "blue";             // not a known value
  j.erase("name");
  j["parts"] = 3;                   // not an object
  j["by_topic"]["qvsim/state"]["count"] = 2.5;    // a fraction for a count
  j["by_topic"]["qvsim/command"]["mean"] = nullptr;  // a non-finite mean: NaN
  j["started_s"] = nullptr;         // an optional's null: empty, no problem
  Outer read;
  read.offset = 99;
  const std::vector<std::string> problems = read_fields(j, read, "x.json");
  const auto has = [&](const std::string& text) {
    for (const std::string& p : problems) {
      if (p.find(text) != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  EXPECT_TRUE(has("x.json/offset: string where an integer belongs"));
  EXPECT_TRUE(has("x.json/done: number where a boolean belongs"));
  EXPECT_TRUE(has("x.json/inner/count: number where a count (non-negative) belongs"));
  EXPECT_TRUE(has("x.json/omega: not an array of 3 numbers"));
  EXPECT_TRUE(has("x.json/colour: not a known value: \"blue\""));
  EXPECT_TRUE(has("x.json/name: missing"));
  EXPECT_TRUE(has("x.json/parts: not an object"));
  EXPECT_TRUE(has("x.json/by_topic/qvsim/state/count: number where an integer belongs"));
  EXPECT_EQ(problems.size(), 8u);
  EXPECT_EQ(read.offset, 99) << "a member that could not be read keeps its value";
  EXPECT_EQ(read.inner.count, 0u);
  EXPECT_DOUBLE_EQ(read.inner.mean, 0.5) << "the rest is read";
  EXPECT_FALSE(read.started_s.has_value());
  EXPECT_EQ(read.by_topic.size(), 2u);
  EXPECT_TRUE(std::isnan(read.by_topic.at("qvsim/command").mean));
}

TEST(JsonFields, ADocumentThatIsNotAnObjectIsOneProblem) {
  Outer read;
  const std::vector<std::string> problems = read_fields(Json::array(), read, "x.json");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0], "x.json: not a JSON object");
}

}  // namespace
}  // namespace qvsim::core
