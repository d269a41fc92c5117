#pragma once
// The command line of qvsim: one CLI11 App, one subcommand per verb. Each *_command.cpp declares
// its verb's flags with the helpers below; run_command_line() parses, prints the help CLI11
// generates (`qvsim --help`, `qvsim VERB --help`) and reports every usage error the same way,
// naming the flag and the reason, then runs the verb:
//   qvsim propagate: --dt: must be > 0, got '-1'
//   qvsim propagate: --omega0: expected 3 comma-separated numbers, got 2 in '1,2'
//   (see qvsim propagate --help)
// Exit codes: --help 0; a usage error 2; otherwise the verb's own.
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/yaml_config.hpp"

namespace qvsim::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;

/// A verb: its subcommand of the qvsim App, and what runs it once the command line is parsed
/// (returning the exit code). A usage error found only then (one flag against another, a file
/// that cannot be opened for --out) is thrown as CLI::ValidationError("--flag", "reason"), and
/// reported like the parser's own.
struct Verb final {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// The look of every help text and usage line, set on `qvsim` before the verbs are added (the
/// subcommands inherit it).
void configure_app(CLI::App& qvsim);

/// A subcommand of `parent` (a verb of qvsim, or a verb's own, as `hosts up`).
CLI::App* add_command(CLI::App& parent, const std::string& name, const std::string& description);

/// Parses argv, then runs the verb it names; the process's exit code.
int run_command_line(CLI::App& qvsim, std::span<const Verb> verbs, int argc, const char* const* argv);

// Value flags (and positionals, named without dashes). Each stores the parsed value in `out`,
// left empty when the flag is not given; a value that is itself a flag ("--dt --duration 1") is
// refused as missing. `value_name` is what the help shows after the flag ("SECONDS").

CLI::Option* add_text(CLI::App& app, const std::string& flag, std::optional<std::string>& out,
                      const std::string& value_name, const std::string& help);
/// A finite number within `bound`.
CLI::Option* add_number(CLI::App& app, const std::string& flag, std::optional<double>& out, core::Bound bound,
                        const std::string& value_name, const std::string& help);
/// Comma-separated finite numbers; the count must be one of `counts`.
CLI::Option* add_numbers(CLI::App& app, const std::string& flag, std::optional<std::vector<double>>& out,
                         std::initializer_list<std::size_t> counts, const std::string& value_name,
                         const std::string& help);
/// A decimal integer in [minimum, maximum].
CLI::Option* add_integer(CLI::App& app, const std::string& flag, std::optional<long>& out, long minimum,
                         long maximum, const std::string& value_name, const std::string& help);

/// The parser behind add_number, for a list a command splits itself ("--periods 1,2,5"); throws
/// CLI::ValidationError naming `flag`. Strict, as are all the numbers here: the whole text must be
/// the number (no blanks, no hex; inf and nan are not finite), read with std::from_chars, so a
/// decimal becomes the nearest double (CLI11's own conversion goes through long double).
double parse_number(const std::string& flag, std::string_view text, core::Bound bound);

}  // namespace qvsim::cli
