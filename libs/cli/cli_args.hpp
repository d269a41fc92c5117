#pragma once
// qvsim's command lines, one CLI11 App each: the qvsim CLI (one subcommand per verb; each
// tools/qvsim/*_command.cpp declares its verb's flags with the helpers below) and each service
// binary (flags only, services/common/service_main.hpp). run_command_line() and parse_program()
// parse, give the help CLI11 generates (`qvsim --help`, `qvsim VERB --help`, `qvsim-dynamics
// --help`) and report every usage error the same way, naming the flag and the reason:
//   qvsim propagate: --dt: must be > 0, got '-1'
//   qvsim propagate: --omega0: expected 3 comma-separated numbers, got 2 in '1,2'
//   (see qvsim propagate --help)
//   qvsim-dynamics: --domain: must be <= 232, got '233'
// Exit codes: --help 0; a usage error 2; otherwise the verb's own.
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/yaml_config.hpp"

// Only cli_args.cpp sees CLI11: its header costs ~5 s of compile time per file that includes it
// (docs/performance.md, "CI stages"), so the verbs declare their flags through the handles below.
namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace qvsim::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;

/// A usage error found once the command line is parsed (one flag against another, a file that
/// cannot be opened for --out): reported like the parser's own, "qvsim VERB: FLAG: reason", exit 2.
class UsageError final : public std::runtime_error {
 public:
  UsageError(const std::string& flag, const std::string& reason) : std::runtime_error(flag + ": " + reason) {}
  /// A reason that names its flags itself ("--secure DIR needs --identity NAME").
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

/// A declared flag or positional.
class Flag final {
 public:
  explicit Flag(CLI::Option* option) : option_(option) {}
  /// The command line must give it.
  Flag& required();

 private:
  CLI::Option* option_;
};

/// A command of a command line (qvsim itself, a verb, a verb's own, as `hosts up`, or a service
/// binary).
class Command final {
 public:
  explicit Command(CLI::App* app) : app_(app) {}
  /// Text printed at the end of the command's --help.
  void footer(const std::string& text);
  /// One of its subcommands must be given.
  void require_subcommand();
  /// Flags it does not know go to its parent (`hosts up --prefix P`).
  void fallthrough();
  /// The command line selected this command.
  bool parsed() const;
  const std::string& name() const;
  /// The CLI11 subcommand (for cli_args.cpp, the one file that includes CLI11).
  CLI::App& app() const { return *app_; }

 private:
  CLI::App* app_;
};

/// A verb: its command, and what runs it once the command line is parsed (returning the exit
/// code; a UsageError it throws is reported like the parser's own).
struct Verb final {
  Command command;
  std::function<int()> run;
};

/// Declares a verb's command and flags on `qvsim`.
using VerbFactory = Verb (*)(Command qvsim);

/// A subcommand of `parent` (a verb of qvsim, or a verb's own, as `hosts up`).
Command add_command(Command parent, const std::string& name, const std::string& description);

/// A command line of verbs (`program` is qvsim): declares the verbs on `program` (with
/// `description` and `footer` in its --help), parses argv, then runs the verb it names; the
/// process's exit code.
int run_command_line(const std::string& program, const std::string& description, const std::string& footer,
                     std::span<const VerbFactory> verbs, int argc, const char* const* argv);

/// A command line without verbs (a service binary): `declare` declares the flags on the
/// program's command, then argv is parsed into them. Returns the --help text if help was asked
/// for (the flags are then not to be used), "" otherwise; throws UsageError "FLAG: reason" for a
/// command line that cannot be used (the same words run_command_line prints).
std::string parse_program(const std::string& program, const std::string& description, const std::string& footer,
                          const std::function<void(Command)>& declare, int argc, const char* const* argv);

/// How a program reports a UsageError from parse_program or its own later checks, on stderr:
/// "PROGRAM: FLAG: reason" and "(see PROGRAM --help)"; returns kExitBadInput.
int report_usage_error(const std::string& program, const UsageError& e);

// Value flags (and positionals, named without dashes). Each stores the parsed value in `out`,
// left empty when the flag is not given; a value that is itself a flag ("--dt --duration 1") is
// refused as missing. `value_name` is what the help shows after the flag ("SECONDS").

Flag add_text(Command app, const std::string& flag, std::optional<std::string>& out,
                      const std::string& value_name, const std::string& help);
/// A switch: `out` becomes true when the flag is given.
Flag add_switch(Command app, const std::string& flag, bool& out, const std::string& help);
/// A finite number within `bound`.
Flag add_number(Command app, const std::string& flag, std::optional<double>& out, core::Bound bound,
                        const std::string& value_name, const std::string& help);
/// Comma-separated finite numbers; the count must be one of `counts`.
Flag add_numbers(Command app, const std::string& flag, std::optional<std::vector<double>>& out,
                         std::initializer_list<std::size_t> counts, const std::string& value_name,
                         const std::string& help);
/// A decimal integer in [minimum, maximum].
Flag add_integer(Command app, const std::string& flag, std::optional<long>& out, long minimum,
                         long maximum, const std::string& value_name, const std::string& help);

/// The parser behind add_number, for a list a command splits itself ("--periods 1,2,5"); throws
/// UsageError naming `flag`. Strict, as are all the numbers here: the whole text must be
/// the number (no blanks, no hex; inf and nan are not finite), read with std::from_chars, so a
/// decimal becomes the nearest double (CLI11's own conversion goes through long double).
double parse_number(const std::string& flag, std::string_view text, core::Bound bound);

}  // namespace qvsim::cli
