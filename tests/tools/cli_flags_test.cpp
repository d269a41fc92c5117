// The command line of every qvsim verb, run as the real binary: the generated --help of each verb
// lists its flags, and every kind of usage error (unknown flag, missing value, bad or
// out-of-range number, a flag given twice, a missing argument, no or an unknown verb) exits 2
// with one message naming the flag and the reason; --help exits 0.
//
// No invocation here may start a run or touch the machine if the parser failed to refuse it: each
// bad command line also carries a second error that the verb itself would refuse before doing
// anything (a bad --dds, a path under /proc, a recording that does not exist), so a regression
// fails the assertion on the message instead of starting DDS participants or host namespaces.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/shell.hpp"

namespace {

namespace fs = std::filesystem;
using qvsim::testing::ProcessResult;
using qvsim::testing::run_captured;

::testing::AssertionResult has_substr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

/// `help` has a line "  ITEM  description" (or "  ITEM" with the description on the next line).
::testing::AssertionResult lists(const std::string& help, const std::string& item) {
  const std::string line_start = "\n  " + item;
  for (std::size_t at = help.find(line_start); at != std::string::npos; at = help.find(line_start, at + 1)) {
    const std::size_t end = at + line_start.size();
    if (end < help.size() && (help[end] == ' ' || help[end] == '\n')) {
      return ::testing::AssertionSuccess();
    }
  }
  return ::testing::AssertionFailure() << "no line for '" << item << "' in\n" << help;
}

class QvsimCliFlags : public ::testing::Test {
 protected:
  void SetUp() override {
    char dir_template[] = "/tmp/qvsim_cli_flags_test_XXXXXX";
    ASSERT_NE(mkdtemp(dir_template), nullptr);
    dir_ = dir_template;
  }
  void TearDown() override { fs::remove_all(dir_); }

  ProcessResult qvsim(const std::string& args) const { return run_captured(QVSIM_BINARY, args, dir_); }

  /// `args` is refused as a usage error of `verb`: exit 2, nothing on stdout, and on stderr
  /// "qvsim VERB: MESSAGE" and where the help is.
  void expect_usage_error(const std::string& verb, const std::string& args, const std::string& message) const {
    const ProcessResult run = qvsim(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.err;
    EXPECT_EQ(run.out, "") << args;
    EXPECT_TRUE(has_substr(run.err, "qvsim " + verb + ": " + message + "\n")) << args;
    EXPECT_TRUE(has_substr(run.err, "(see qvsim " + verb)) << args;
  }

  fs::path dir_;
};

struct HelpCase final {
  std::string command;             // "hosts up"
  std::vector<std::string> lists;  // flags, positionals, subcommands
};

const std::vector<HelpCase> kHelp = {
    {"propagate",
     {"--inertia Ixx,Iyy,Izz[,Ixy,Ixz,Iyz]", "--omega0 wx,wy,wz", "--q0 x,y,z,w", "--integrator vi|rk4|midpoint|rk45",
      "--dt SECONDS", "--duration SECONDS", "--every N", "--out FILE.csv", "--scenario FILE.yaml"}},
    {"paper", {"--out DIR (required)", "--quick", "--no-plots", "--python PATH", "--plot-script PATH"}},
    {"fig9",
     {"--out DIR (required)", "--seeds N", "--periods LIST", "--filters LIST", "--threads N", "--no-plots",
      "--python PATH", "--plot-script PATH"}},
    {"run",
     {"SCENARIO.yaml", "--duration SECONDS", "--dds fastdds|cyclone|inproc|SERVICE=VENDOR,...", "--domain N",
      "--out DIR", "--no-record", "--log-level trace|debug|info|warn|error", "--timeout SECONDS",
      "--deployment FILE", "--hosts-prefix PREFIX", "--secure KEYSTORE_DIR", "--compression none|zstd|lz4"}},
    {"hosts", {"--prefix PREFIX", "up", "down"}},
    {"hosts up", {"N (required)"}},
    {"keystore", {"init", "add"}},
    {"keystore init", {"DIR (required)"}},
    {"keystore add", {"DIR (required)", "NAME (required)", "--role ROLE"}},
    {"report",
     {"FILE.mcap|RUNDIR (required)", "--out DIR (required)", "--tolerant", "--no-plots", "--python PATH",
      "--plot-script PATH"}},
    {"fault",
     {"KIND (required)", "--run DIR (required)", "--target SERVICE", "--topic TOPIC", "--peer SERVICE",
      "--delay-s SECONDS", "--probability P", "--percent P", "--at-s SIM_SECONDS", "--duration-s SECONDS",
      "--restart-after-s SECONDS", "--id N", "--wait-s SECONDS"}},
    {"replay",
     {"FILE.mcap (required)", "--rate X", "--topics LIST", "--dds fastdds|cyclone|inproc", "--domain N",
      "--interfaces ADDR,...", "--wait-readers N", "--tolerant", "--secure DIR", "--identity NAME"}},
    {"mcap", {"info", "recover"}},
    {"mcap info", {"FILE.mcap (required)", "--json"}},
    {"mcap recover", {"FILE.mcap (required)", "--out FILE", "--compression none|zstd|lz4"}},
};

TEST_F(QvsimCliFlags, EveryVerbsHelpListsItsFlagsAndExitsZero) {
  for (const HelpCase& c : kHelp) {
    for (const char* help : {" --help", " -h"}) {
      const ProcessResult run = qvsim(c.command + help);
      EXPECT_EQ(run.exit_code, 0) << c.command << help << "\n" << run.err;
      EXPECT_EQ(run.err, "") << c.command;
      EXPECT_TRUE(has_substr(run.out, "usage: qvsim " + c.command + " ")) << c.command;
      EXPECT_TRUE(has_substr(run.out, "-h,--help")) << c.command;
      for (const std::string& item : c.lists) {
        EXPECT_TRUE(lists(run.out, item)) << c.command;
      }
      EXPECT_TRUE(has_substr(run.out, "\nExit codes: ")) << c.command;
    }
  }
}

TEST_F(QvsimCliFlags, Fig9HelpListsTheFilterIds) {
  EXPECT_TRUE(has_substr(qvsim("fig9 --help").out, "\nfilter ids: ekf-eu, ekf-e1, ekf-es, ekf-d1, ekf-ds, vi-1, vi-s\n"));
}

TEST_F(QvsimCliFlags, TopLevelHelpListsEveryVerb) {
  for (const char* help : {"--help", "-h", "help"}) {
    const ProcessResult run = qvsim(help);
    EXPECT_EQ(run.exit_code, 0) << help;
    EXPECT_TRUE(has_substr(run.out, "usage: qvsim [flags] COMMAND")) << help;
    for (const char* verb : {"propagate", "paper", "fig9", "run", "hosts", "keystore", "report", "fault", "replay",
                             "mcap"}) {
      EXPECT_TRUE(has_substr(run.out, std::string("\n  ") + verb + " ")) << help << ": " << verb;
    }
    EXPECT_FALSE(has_substr(run.out, "  help ")) << "the `help` spelling is not a verb of its own";
  }
}

TEST_F(QvsimCliFlags, NoVerbOrAnUnknownVerbExitsTwoWithTheUsage) {
  const ProcessResult none = qvsim("");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_TRUE(has_substr(none.err, "qvsim: no command given\n"));
  EXPECT_TRUE(has_substr(none.err, "usage: qvsim [flags] COMMAND"));
  const ProcessResult unknown = qvsim("frobnicate --out x");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(has_substr(unknown.err, "qvsim: unknown command 'frobnicate'\n"));
  EXPECT_TRUE(has_substr(unknown.err, "usage: qvsim [flags] COMMAND"));
  EXPECT_EQ(unknown.out, "");
  const ProcessResult flag = qvsim("--frobnicate");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_TRUE(has_substr(flag.err, "qvsim: unknown command '--frobnicate'\n"));
}

TEST_F(QvsimCliFlags, ASubcommandIsRequiredWhereThereAreSome) {
  expect_usage_error("hosts", "hosts", "no command given (up, down)");
  expect_usage_error("hosts", "hosts sideways", "unknown command 'sideways' (up, down)");
  expect_usage_error("keystore", "keystore", "no command given (init, add)");
  expect_usage_error("mcap", "mcap", "no command given (info, recover)");
  expect_usage_error("mcap", "mcap dump /nonexistent.mcap", "unknown command 'dump' (info, recover)");
}

TEST_F(QvsimCliFlags, AnUnknownFlagIsNamed) {
  const std::string keys = (dir_ / "keys").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"propagate", "propagate --bogus 1"},
      {"paper", "paper --out /proc/qvsim-no --bogus"},
      {"fig9", "fig9 --out /proc/qvsim-no --periods 1000 --bogus"},
      {"run", "run --dds nope --bogus"},
      {"hosts", "hosts up 3 --prefix 'bad prefix' --bogus"},
      {"hosts", "hosts --bogus down --prefix 'bad prefix'"},
      {"keystore", "keystore init '" + keys + "' --bogus"},
      {"report", "report /nonexistent.mcap --out /proc/qvsim-no --bogus=1"},
      {"fault", "fault --run /nonexistent pause --target sensors --bogus"},
      {"replay", "replay /nonexistent.mcap --bogus"},
      {"mcap", "mcap info /nonexistent.mcap --bogus"},
      {"mcap", "mcap recover /nonexistent.mcap -x"},
  };
  for (const auto& [verb, args] : cases) {
    const std::string flag = args.ends_with("-x") ? "-x" : "--bogus";
    expect_usage_error(verb, args, flag + ": unknown flag");
  }
  EXPECT_FALSE(fs::exists(keys)) << "the keystore command ran despite the unknown flag";
}

TEST_F(QvsimCliFlags, AMissingValueIsNamed) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"propagate", "propagate --inertia 1,2,3 --dt"},                      // the command line ends
      {"propagate", "propagate --dt --duration 1"},                         // another flag follows
      {"run", "run --dds nope --timeout"},
      {"paper", "paper --out"},
      {"fig9", "fig9 --out /proc/qvsim-no --seeds --no-plots"},
      {"hosts", "hosts up 3 --prefix"},
      {"keystore", "keystore add /nonexistent x --role"},
      {"fault", "fault pause --target sensors --run"},
      {"replay", "replay /nonexistent.mcap --rate"},
      {"mcap", "mcap recover /nonexistent.mcap --out"},
  };
  const std::vector<std::string> expected = {
      "--dt: missing value SECONDS", "--dt: missing value SECONDS",     "--timeout: missing value SECONDS",
      "--out: missing value DIR",    "--seeds: missing value N",        "--prefix: missing value PREFIX",
      "--role: missing value ROLE",  "--run: missing value DIR",        "--rate: missing value X",
      "--out: missing value FILE",
  };
  ASSERT_EQ(cases.size(), expected.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    expect_usage_error(cases[i].first, cases[i].second, expected[i]);
  }
}

TEST_F(QvsimCliFlags, ABadOrOutOfRangeNumberIsNamedWithTheReason) {
  struct Case final {
    std::string verb;
    std::string args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"propagate", "propagate --dt abc", "--dt: 'abc' is not a number"},
      {"propagate", "propagate --dt=-0.5", "--dt: must be > 0, got '-0.5'"},
      {"propagate", "propagate --duration inf", "--duration: must be finite, got 'inf'"},
      {"propagate", "propagate --dt 0x10", "--dt: '0x10' is not a number"},
      {"propagate", "propagate --omega0 1,2", "--omega0: expected 3 comma-separated numbers, got 2 in '1,2'"},
      {"propagate", "propagate --inertia 1,x,3", "--inertia: entry 2 of '1,x,3', 'x', is not a finite number"},
      {"propagate", "propagate --every 1.5", "--every: '1.5' is not an integer"},
      {"propagate", "propagate --every 0", "--every: must be >= 1, got '0'"},
      {"run", "run --duration -1 --dds nope", "--duration: must be > 0, got '-1'"},
      {"run", "run --domain 999 --dds nope", "--domain: must be <= 232, got '999'"},
      {"run", "run --domain -1 --dds nope", "--domain: must be >= 0, got '-1'"},
      {"run", "run --compression gzip --dds nope", "--compression: expected none, zstd or lz4, got 'gzip'"},
      {"run", "run --compression zstd --no-record --dds nope", "--compression: not with --no-record (nothing is recorded)"},
      {"fig9", "fig9 --out /proc/qvsim-no --seeds 0", "--seeds: must be >= 1, got '0'"},
      {"fig9", "fig9 --out /proc/qvsim-no --periods 1,x", "--periods: 'x' is not a number"},
      {"fig9", "fig9 --out /proc/qvsim-no --periods 1000", "--periods: 1000 s is longer than the 400 s run"},
      {"hosts", "hosts up 0", "N: must be >= 1, got '0'"},
      {"hosts", "hosts up 251", "N: must be <= 250, got '251'"},
      {"hosts", "hosts up three", "N: 'three' is not an integer"},
      {"fault", "fault --run /nonexistent drop --target sensors --topic t --probability x",
       "--probability: 'x' is not a number"},
      {"fault", "fault --run /nonexistent pause --target sensors --duration-s 0", "--duration-s: must be > 0, got '0'"},
      {"replay", "replay /nonexistent.mcap --rate -1", "--rate: must be >= 0, got '-1'"},
      {"replay", "replay /nonexistent.mcap --wait-readers 0", "--wait-readers: must be >= 1, got '0'"},
  };
  for (const Case& c : cases) {
    expect_usage_error(c.verb, c.args, c.message);
  }
}

TEST_F(QvsimCliFlags, FaultTimesOffTheRunsTickGridAreRefused) {
  // A live run's control.json (this test's pid: alive; tick 0.02 s): the refusal comes before the
  // bus is joined, so no participant is made.
  const fs::path run = dir_ / "run";
  fs::create_directories(run);
  std::ofstream(run / "control.json")
      << R"({"pid": )" << ::getpid() << R"(, "out_dir": ")" << run.string()
      << R"(", "backend": "cyclone", "domain": 17, "qos_set": "lockstep", "interfaces": "127.0.0.1",
          "discovery": "multicast", "peers": "", "server_address": "", "server_port": 0, "keystore": "",
          "netns": "", "tick_s": 0.02, "lockstep": true, "fault_readers": 6})";
  const std::string delay = "fault --run " + run.string() +
                            " delay --target sensors --topic qvsim/measurement/vector --delay-s 0.1 ";
  expect_usage_error("fault", delay + "--at-s 1.01",
                     "--at-s: 1.01 s is not on the run's tick grid (dynamics.tick_s = 0.02 s): a topic fault starts "
                     "and ends on whole ticks");
  expect_usage_error("fault", delay + "--at-s 1 --duration-s 0.03",
                     "--duration-s: 0.03 s is not on the run's tick grid (dynamics.tick_s = 0.02 s): a topic fault "
                     "starts and ends on whole ticks");
  // A wall-clock duration is rounded to whole ticks, but not to none (0 ticks: until cleared).
  expect_usage_error("fault", "fault --run " + run.string() + " pause --target sensors --duration-s 0.009",
                     "--duration-s: 0.009 s is under one tick of the run (dynamics.tick_s = 0.02 s)");
}

TEST_F(QvsimCliFlags, AFlagGivenTwiceIsRefused) {
  expect_usage_error("propagate", "propagate --dt 1 --dt 2", "--dt: given more than once");
  expect_usage_error("paper", "paper --quick --quick --out /proc/qvsim-no", "--quick: given more than once");
  expect_usage_error("run", "run --dds nope --domain 1 --domain=2", "--domain: given more than once");
}

TEST_F(QvsimCliFlags, MissingOrExtraArgumentsAreNamed) {
  expect_usage_error("report", "report --out /proc/qvsim-no", "FILE.mcap|RUNDIR: required");
  expect_usage_error("report", "report /nonexistent.mcap", "--out: required");
  expect_usage_error("paper", "paper --quick", "--out: required");
  expect_usage_error("fault", "fault pause --target sensors", "--run: required");
  expect_usage_error("fault", "fault --run /nonexistent", "KIND: required");
  expect_usage_error("fault", "fault --run /nonexistent frobnicate", "KIND: unknown fault kind 'frobnicate'");
  expect_usage_error("replay", "replay --rate 0", "FILE.mcap: required");
  expect_usage_error("keystore", "keystore init", "DIR: required");
  expect_usage_error("keystore", "keystore add /nonexistent", "NAME: required");
  expect_usage_error("hosts", "hosts up", "N: required");
  expect_usage_error("propagate", "propagate extra", "unexpected argument 'extra'");
  expect_usage_error("run", "run a.yaml b.yaml --dds nope", "unexpected argument 'b.yaml'");
  expect_usage_error("hosts", "hosts up 3 4 --prefix 'bad prefix'", "unexpected argument '4'");
}

TEST_F(QvsimCliFlags, ChecksAcrossFlagsAreUsageErrorsToo) {
  expect_usage_error("propagate", "propagate --omega0 1,2,3 --dt 1 --duration 1",
                     "--inertia: required (or spacecraft.inertia_kg_m2 in the --scenario file)");
  expect_usage_error("run", "run --hosts-prefix x", "--hosts-prefix: only with --deployment");
  expect_usage_error("run", "run --dds sensors=bogus", "--dds sensors: expected fastdds or cyclone, got 'bogus'");
  expect_usage_error("replay", "replay /nonexistent.mcap --identity sensors", "--identity: only with --secure DIR");
  expect_usage_error("fault", "fault --run /nonexistent pause --target sensors --delay-s 1",
                     "--delay-s: not for pause");
}

TEST_F(QvsimCliFlags, FailuresAfterParsingKeepTheVerbsExitCodes) {
  // Runtime failure: no run to join (1). Bad input that only the verb can see: no recording (2).
  const ProcessResult fault = qvsim("fault --run '" + dir_.string() + "' pause --target sensors --wait-s 0");
  EXPECT_EQ(fault.exit_code, 1) << fault.err;
  EXPECT_TRUE(has_substr(fault.err, "qvsim fault: ")) << fault.err;
  const ProcessResult mcap = qvsim("mcap info '" + (dir_ / "none.mcap").string() + "'");
  EXPECT_EQ(mcap.exit_code, 2) << mcap.err;
  EXPECT_TRUE(has_substr(mcap.err, "qvsim mcap info: ")) << mcap.err;
}

}  // namespace
