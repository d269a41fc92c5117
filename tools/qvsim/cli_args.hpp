#pragma once
// Command-line flags of the qvsim subcommands: "--name VALUE", "--name=VALUE" and plain switches,
// declared per command, with parse errors that name the flag and the reason, e.g.
//   --dt: must be > 0, got '-1'
//   --omega0: expected 3 comma-separated numbers, got 2 in '1,2'
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/yaml_config.hpp"

namespace qvsim::cli {

/// Bad command-line input; what() names the flag.
class UsageError final : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FlagSpec final {
  std::string_view name;        ///< with the dashes, "--dt"
  std::string_view value_name;  ///< "SECONDS"; empty for a switch that takes no value
  std::string_view help;
};

class ParsedFlags final {
 public:
  /// Throws UsageError for an unknown flag, a positional argument, a missing value, or a flag
  /// given twice.
  static ParsedFlags parse(std::span<const std::string> args, std::span<const FlagSpec> specs);

  bool has(std::string_view flag) const;
  /// The value of a flag that takes one, if given.
  std::optional<std::string> value(std::string_view flag) const;

 private:
  std::vector<std::pair<std::string, std::string>> given_;  // flag, value ("" for switches)
};

/// One line per flag: "  --dt SECONDS   help".
std::string flags_help(std::span<const FlagSpec> specs);

/// A finite number within `bound`.
double parse_number(std::string_view flag, std::string_view text, core::Bound bound = core::Bound::any);
/// Comma-separated finite numbers; the count must be one of `counts`.
std::vector<double> parse_numbers(std::string_view flag, std::string_view text,
                                  std::initializer_list<std::size_t> counts);
/// A decimal integer ≥ minimum.
long parse_integer(std::string_view flag, std::string_view text, long minimum);

}  // namespace qvsim::cli
