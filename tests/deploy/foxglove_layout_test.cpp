// deploy/foxglove/qvsim_layout.json against what qvsim records: every message path of its panels
// (`topic.field[index].field...`, Foxglove's syntax) names a qvsim topic (the bus's topic table)
// and fields that the topic's struct in idl/qvsim.idl has, indexed within their array or sequence
// bound, ending on a number; the user script reads only IDL fields of its input topics and the
// plots of its output topic only fields it declares; the mosaic holds exactly the configured
// panels. A renamed IDL field fails here (checked below on a copy of the IDL with one renamed).
// And the script, run by Node as Foxglove runs it, computes the analytic attitude error.
#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/node_tooling.hpp"
#include "../support/report_recordings.hpp"
#include "bus/cdr_codec.hpp"
#include "bus/topics.hpp"
#include "core/json_file.hpp"

namespace qvsim {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- the IDL ----------------------------------------------------------------------------------

struct Member final {
  std::string type;                 ///< element type ("double", "Header", ...)
  std::optional<std::size_t> bound;  ///< array size or sequence bound; nullopt: a single value
};
using Struct = std::map<std::string, Member>;
using Structs = std::map<std::string, Struct>;  ///< by unscoped name

/// The structs of an IDL text like idl/qvsim.idl: `struct Name { type name; type name[N];
/// sequence<type, N> name; ... };`, comments removed.
Structs parse_idl(std::string text) {
  text = std::regex_replace(text, std::regex("//[^\n]*"), "");
  Structs out;
  const std::regex struct_re(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex member_re(R"(^\s*(.*?)\s+(\w+)\s*(?:\[(\d+)\])?\s*$)");
  const std::regex sequence_re(R"(sequence\s*<\s*([\w ]+?)\s*,\s*(\d+)\s*>)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), struct_re); it != std::sregex_iterator(); ++it) {
    Struct& s = out[(*it)[1]];
    std::stringstream members((*it)[2].str());
    for (std::string m; std::getline(members, m, ';');) {
      std::smatch mm;
      if (!std::regex_match(m, mm, member_re)) {
        continue;  // blank
      }
      Member member{mm[1], mm[3].matched ? std::optional<std::size_t>(std::stoul(mm[3])) : std::nullopt};
      std::smatch sm;
      if (std::regex_match(member.type, sm, sequence_re)) {
        member = Member{sm[1], std::stoul(sm[2])};
      }
      s[mm[2]] = member;
    }
  }
  return out;
}

bool numeric(const std::string& type) {
  static const std::set<std::string> kNumbers = {"double", "float", "long", "unsigned long", "long long",
                                                 "unsigned long long", "short", "unsigned short", "boolean", "octet"};
  return kNumbers.contains(type);
}

// ---- the layout -------------------------------------------------------------------------------

struct Script final {
  std::vector<std::string> inputs;
  std::string output;
  Struct output_fields;  ///< `type Output = { name: number[]; ... }`: arrays unbounded
  std::vector<std::pair<std::string, std::vector<std::string>>> reads;  ///< IDL struct, the fields declared for it
};

/// The user script's inputs, output and types (see deploy/foxglove/qvsim_layout.json).
Script parse_script(const std::string& source) {
  Script s;
  std::smatch m;
  if (std::regex_search(source, m, std::regex(R"(export const inputs = \[([^\]]*)\])"))) {
    const std::string list = m[1];
    const std::regex quoted("\"([^\"]+)\"");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), quoted); it != std::sregex_iterator(); ++it) {
      s.inputs.push_back((*it)[1]);
    }
  }
  if (std::regex_search(source, m, std::regex(R"re(export const output = "([^"]+)")re"))) {
    s.output = m[1];
  }
  const std::regex field_re(R"((\w+)\s*:\s*([^;]+))");
  if (std::regex_search(source, m, std::regex(R"(type Output = \{([^}]*)\})"))) {
    const std::string body = m[1];
    for (auto it = std::sregex_iterator(body.begin(), body.end(), field_re); it != std::sregex_iterator(); ++it) {
      const std::string type = (*it)[2];
      s.output_fields[(*it)[1]] =
          Member{"double", type.find("[]") != std::string::npos ? std::optional<std::size_t>(SIZE_MAX) : std::nullopt};
    }
  }
  const std::regex read_re(R"(type \w+ = \{([^}]*)\}; // qvsim::(\w+))");
  for (auto it = std::sregex_iterator(source.begin(), source.end(), read_re); it != std::sregex_iterator(); ++it) {
    std::vector<std::string> fields;
    const std::string body = (*it)[1];
    for (auto f = std::sregex_iterator(body.begin(), body.end(), field_re); f != std::sregex_iterator(); ++f) {
      fields.push_back((*f)[1]);
    }
    s.reads.emplace_back((*it)[2], fields);
  }
  return s;
}

/// What is wrong with message path `path` ("" if nothing): topic, fields, indexes, final type.
std::string check_path(const std::string& path, const Structs& idl, const Script& script, bool must_be_number) {
  std::smatch m;
  if (!std::regex_match(path, m, std::regex(R"(([A-Za-z0-9_/-]+)((?:\.\w+(?:\[\d+\])?)*))"))) {
    return "not a message path of the form topic.field[index]";
  }
  const std::string topic = m[1];
  const Struct* current = nullptr;
  if (topic == script.output) {
    current = &script.output_fields;
  } else if (const auto id = bus::topic_from_name(topic)) {
    const std::string scoped(bus::type_name(*id));  // "qvsim::TruthState"
    const auto it = idl.find(scoped.substr(scoped.rfind(':') + 1));
    if (it == idl.end()) {
      return "topic " + topic + ": its type " + scoped + " is not in the IDL";
    }
    current = &it->second;
  } else {
    return "no qvsim topic (or script output) " + topic;
  }
  const std::string rest = m[2];
  const std::regex part_re(R"(\.(\w+)(?:\[(\d+)\])?)");
  std::optional<Member> last;
  for (auto it = std::sregex_iterator(rest.begin(), rest.end(), part_re); it != std::sregex_iterator(); ++it) {
    if (current == nullptr) {
      return "field " + (*it)[1].str() + " after a field that is not a struct";
    }
    const auto field = current->find((*it)[1]);
    if (field == current->end()) {
      return "no field " + (*it)[1].str() + " in " + topic + "'s type";
    }
    const Member& member = field->second;
    if ((*it)[2].matched != member.bound.has_value()) {
      return "field " + field->first + (member.bound ? " is an array: index it" : " is not an array");
    }
    if ((*it)[2].matched && std::stoul((*it)[2]) >= *member.bound) {
      return "index " + (*it)[2].str() + " of " + field->first + " beyond its bound " + std::to_string(*member.bound);
    }
    const auto nested = idl.find(member.type);
    current = nested == idl.end() ? nullptr : &nested->second;
    last = member;
  }
  if (must_be_number && (!last || !numeric(last->type))) {
    return "does not end on a number";
  }
  return "";
}

/// Every problem of `layout` against `idl`, one line each.
std::vector<std::string> layout_problems(const core::Json& layout, const Structs& idl) {
  std::vector<std::string> problems;
  const core::Json& nodes = layout.at("userNodes");
  if (nodes.size() != 1) {
    problems.push_back("expected one user script, found " + std::to_string(nodes.size()));
    return problems;
  }
  const Script script = parse_script(nodes.begin()->at("sourceCode").get<std::string>());
  if (script.output.rfind("/studio_script/", 0) != 0) {
    problems.push_back("the script's output topic must start with /studio_script/: '" + script.output + "'");
  }
  if (script.output_fields.empty()) {
    problems.push_back("the script declares no `type Output`");
  }
  for (const std::string& topic : script.inputs) {
    if (!bus::topic_from_name(topic)) {
      problems.push_back("script input " + topic + " is not a qvsim topic");
    }
  }
  for (const auto& [type, fields] : script.reads) {
    const auto s = idl.find(type);
    for (const std::string& f : fields) {
      if (s == idl.end() || !s->second.contains(f)) {
        problems.push_back("the script reads " + type + "." + f + ", which the IDL does not have");
      }
    }
  }
  if (script.reads.size() < 3) {
    problems.push_back("the script should declare the fields it reads of Header, TruthState, AttitudeEstimate");
  }

  std::set<std::string> panels;
  for (const auto& [id, config] : layout.at("configById").items()) {
    panels.insert(id);
    if (config.contains("paths")) {
      for (const core::Json& p : config.at("paths")) {
        const std::string path = p.at("value");
        if (const std::string why = check_path(path, idl, script, true); !why.empty()) {
          problems.push_back(id + ": " + path + ": " + why);
        }
      }
    }
    if (config.contains("topicPath")) {
      const std::string path = config.at("topicPath");
      if (const std::string why = check_path(path, idl, script, false); !why.empty()) {
        problems.push_back(id + ": " + path + ": " + why);
      }
    }
  }
  // The mosaic: a panel id or {first, second, direction, splitPercentage}.
  std::multiset<std::string> placed;
  std::vector<const core::Json*> todo{&layout.at("layout")};
  while (!todo.empty()) {
    const core::Json* node = todo.back();
    todo.pop_back();
    if (node->is_string()) {
      placed.insert(node->get<std::string>());
    } else {
      todo.push_back(&node->at("first"));
      todo.push_back(&node->at("second"));
    }
  }
  if (std::set<std::string>(placed.begin(), placed.end()) != panels || placed.size() != panels.size()) {
    problems.push_back("the layout tree does not place every configured panel exactly once");
  }
  return problems;
}

core::Json layout_json() {
  return core::Json::parse(slurp(fs::path(QVSIM_SOURCE_DIR) / "deploy" / "foxglove" / "qvsim_layout.json"));
}
std::string idl_text() { return slurp(fs::path(QVSIM_SOURCE_DIR) / "idl" / "qvsim.idl"); }

TEST(FoxgloveLayout, EveryPathAndFieldIsInTheIdl) {
  const core::Json layout = layout_json();
  const std::vector<std::string> problems = layout_problems(layout, parse_idl(idl_text()));
  for (const std::string& p : problems) {
    ADD_FAILURE() << p;
  }
}

// The panels the issue asks for are there: attitude error with ±3σ per axis, body rates, wheel
// momenta, commanded torque, the estimate's raw messages.
TEST(FoxgloveLayout, HasThePlotsOfARun) {
  const core::Json layout = layout_json();
  std::multiset<std::string> paths;
  std::string raw;
  for (const auto& [id, config] : layout.at("configById").items()) {
    if (config.contains("paths")) {
      for (const core::Json& p : config.at("paths")) {
        paths.insert(p.at("value").get<std::string>());
      }
    }
    if (id.rfind("RawMessages!", 0) == 0) {
      raw = config.at("topicPath");
    }
  }
  for (int i = 0; i < 3; ++i) {
    const std::string k = "[" + std::to_string(i) + "]";
    for (const std::string& p :
         {"/studio_script/qvsim_attitude_error.dtheta_deg" + k, "/studio_script/qvsim_attitude_error.sigma3_deg" + k,
          "/studio_script/qvsim_attitude_error.neg_sigma3_deg" + k, "qvsim/state.omega_BN_B" + k,
          "qvsim/estimate.omega_BN_B" + k, "qvsim/state.h_wheels_B" + k, "qvsim/command.torque_B" + k,
          "qvsim/command.wheel_torques" + k}) {
      EXPECT_EQ(paths.count(p), 1u) << p;
    }
  }
  EXPECT_EQ(raw, "qvsim/estimate");
}

// The check can fail: the same layout against the IDL with one field renamed, against one whose
// sequence is shorter, and a layout with a typo in a path.
TEST(FoxgloveLayout, TheCheckFindsARenamedFieldAndABadPath) {
  const core::Json layout = layout_json();
  const std::string idl = idl_text();
  ASSERT_NE(idl.find("double omega_BN_B[3];"), std::string::npos);
  const std::string renamed = std::regex_replace(idl, std::regex(R"(double omega_BN_B\[3\];)"), "double omega_B[3];");
  std::vector<std::string> problems = layout_problems(layout, parse_idl(renamed));
  EXPECT_EQ(std::count_if(problems.begin(), problems.end(),
                          [](const std::string& p) { return p.find("no field omega_BN_B") != std::string::npos; }),
            6);  // three truth and three estimate rates

  const std::string short_sequence =
      std::regex_replace(idl, std::regex(R"(sequence<double, 12> wheel_torques)"), "sequence<double, 2> wheel_torques");
  problems = layout_problems(layout, parse_idl(short_sequence));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("index 2 of wheel_torques beyond its bound 2"), std::string::npos) << problems[0];

  const std::string no_covariance = std::regex_replace(idl, std::regex(R"(\bcovariance;)"), "cov;");
  problems = layout_problems(layout, parse_idl(no_covariance));
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("the script reads AttitudeEstimate.covariance"), std::string::npos) << problems[0];

  core::Json typo = layout;
  typo["configById"]["Plot!wheel_momenta"]["paths"][0]["value"] = "qvsim/state.h_wheel_B[0]";
  typo["configById"]["Plot!body_rates"]["paths"][0]["value"] = "qvsim/sate.omega_BN_B[0]";
  typo["configById"]["Plot!commanded_torque"]["paths"][0]["value"] = "qvsim/command.torque_B";
  problems = layout_problems(typo, parse_idl(idl));
  ASSERT_EQ(problems.size(), 3u);  // in the order of configById
  EXPECT_NE(problems[0].find("no qvsim topic (or script output) qvsim/sate"), std::string::npos) << problems[0];
  EXPECT_NE(problems[1].find("no field h_wheel_B"), std::string::npos) << problems[1];
  EXPECT_NE(problems[2].find("torque_B is an array: index it"), std::string::npos) << problems[2];
}

// The user script computes what `qvsim report` computes: run by Node (tests/mcap/node/
// run_layout_script.mjs: type-checked and compiled by typescript, fed the messages as Foxglove's
// omgidl decoder gives them) over the report tests' synthetic recording, its last output of
// every estimate tick is the analytic attitude error δθ_B = −R(q)ᵀ error_N and ±3σ_B, in degrees.
TEST(FoxgloveLayout, TheScriptPlotsTheAnalyticAttitudeError) {
  QVSIM_REQUIRE_NODE_TOOLING(QVSIM_NODE_EXECUTABLE, QVSIM_MCAP_NODE_DIR);
  const report_test::TempDir dir;
  const report_test::Synthetic s;
  report_test::write_synthetic(dir / "run.mcap", s);
  const auto run_script = [&](const fs::path& layout) {
    return std::string("'") + QVSIM_NODE_EXECUTABLE + "' '" + QVSIM_MCAP_NODE_DIR + "/run_layout_script.mjs' '" +
           layout.string() + "' '" + (dir / "run.mcap").string() + "'";
  };
  const fs::path layout = fs::path(QVSIM_SOURCE_DIR) / "deploy" / "foxglove" / "qvsim_layout.json";
  const std::string out = testing::output_of(run_script(layout));
  std::map<std::uint64_t, std::vector<double>> last;  // tick -> its last output's numbers
  std::size_t outputs = 0;
  std::stringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::stringstream words(line);
    std::string word;
    words >> word;
    ASSERT_EQ(word, "output") << line;
    std::uint64_t tick = 0;
    double t = 0.0;
    words >> tick >> t;
    std::vector<double> v;
    for (double x = 0.0; words >> x;) {
      v.push_back(x);
    }
    ASSERT_EQ(v.size(), 9u) << line;  // dtheta_deg, sigma3_deg, neg_sigma3_deg
    EXPECT_DOUBLE_EQ(t, s.t(tick));
    last[tick] = v;
    ++outputs;
  }
  ASSERT_EQ(last.size(), s.estimate_ticks()) << out;
  EXPECT_EQ(outputs, s.estimate_ticks() + 1);  // the duplicated tick's wrong estimate first
  constexpr double kDeg = 180.0 / std::numbers::pi;
  for (const auto& [tick, v] : last) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    const Eigen::Vector3d expected = s.expected_dtheta_B(tick) * kDeg;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(v[static_cast<std::size_t>(i)], expected[i], 1e-9);
      EXPECT_NEAR(v[static_cast<std::size_t>(3 + i)], 3.0 * s.sigma_B[i] * kDeg, 1e-12);
      EXPECT_EQ(v[static_cast<std::size_t>(6 + i)], -v[static_cast<std::size_t>(3 + i)]);
    }
  }

  // The script is type-checked before it runs (strict, as Foxglove's editor checks it): a field
  // its types do not declare is an error, not an undefined at run time.
  core::Json broken = core::Json::parse(slurp(layout));
  std::string& code = broken["userNodes"].begin()->at("sourceCode").get_ref<std::string&>();
  ASSERT_NE(code.find("quat(truth.q_BN)"), std::string::npos);
  code.replace(code.find("quat(truth.q_BN)"), 16, "quat(truth.q_B)");
  std::ofstream(dir / "broken.json") << broken.dump();
  EXPECT_EQ(testing::sh(run_script(dir / "broken.json") + " 2>'" + (dir / "err.txt").string() + "' >/dev/null"), 1);
  EXPECT_NE(slurp(dir / "err.txt").find("Property 'q_B' does not exist on type 'Truth'"), std::string::npos)
      << slurp(dir / "err.txt");
}

}  // namespace
}  // namespace qvsim
