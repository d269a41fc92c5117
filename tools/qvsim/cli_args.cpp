#include "cli_args.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

namespace qvsim::cli {
namespace {

const FlagSpec* find_spec(std::span<const FlagSpec> specs, std::string_view name) {
  const auto it = std::find_if(specs.begin(), specs.end(), [&](const FlagSpec& s) { return s.name == name; });
  return it == specs.end() ? nullptr : &*it;
}

// Not "quoted": std::quoted (<iomanip>) would win the overload by ADL for a std::string argument.
std::string single_quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string counts_text(std::initializer_list<std::size_t> counts) {
  std::string out;
  for (std::size_t n : counts) {
    if (!out.empty()) {
      out += " or ";
    }
    out += std::to_string(n);
  }
  return out;
}

// Strict: the whole text must be one number (from_chars rejects leading blanks and '+').
std::optional<double> to_double(std::string_view text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
  }
  double x = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    return std::nullopt;
  }
  return x;
}

}  // namespace

ParsedFlags ParsedFlags::parse(std::span<const std::string> args, std::span<const FlagSpec> specs) {
  ParsedFlags out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.rfind("--", 0) != 0) {
      throw UsageError("unexpected argument " + single_quoted(arg) + " (flags start with --)");
    }
    const std::size_t eq = arg.find('=');
    const std::string name = arg.substr(0, eq);
    const FlagSpec* spec = find_spec(specs, name);
    if (spec == nullptr) {
      throw UsageError(name + ": unknown flag");
    }
    if (out.has(name)) {
      throw UsageError(name + ": given more than once");
    }
    std::string value;
    if (spec->value_name.empty()) {
      if (eq != std::string::npos) {
        throw UsageError(name + ": takes no value");
      }
    } else if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
    } else if (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) {
      value = args[++i];
    } else {
      throw UsageError(name + ": missing value " + std::string(spec->value_name));
    }
    out.given_.emplace_back(name, value);
  }
  return out;
}

bool ParsedFlags::has(std::string_view flag) const {
  return std::any_of(given_.begin(), given_.end(), [&](const auto& g) { return g.first == flag; });
}

std::optional<std::string> ParsedFlags::value(std::string_view flag) const {
  for (const auto& [name, value] : given_) {
    if (name == flag) {
      return value;
    }
  }
  return std::nullopt;
}

std::string flags_help(std::span<const FlagSpec> specs) {
  std::string out;
  for (const FlagSpec& s : specs) {
    std::string head = "  ";
    head.append(s.name);
    if (!s.value_name.empty()) {
      head.append(" ").append(s.value_name);
    }
    head.resize(std::max<std::size_t>(head.size() + 2, 34), ' ');
    out.append(head).append(s.help).append("\n");
  }
  return out;
}

double parse_number(std::string_view flag, std::string_view text, core::Bound bound) {
  const std::optional<double> x = to_double(text);
  if (!x) {
    throw UsageError(std::string(flag) + ": " + single_quoted(text) + " is not a number");
  }
  if (!std::isfinite(*x)) {
    throw UsageError(std::string(flag) + ": must be finite, got " + single_quoted(text));
  }
  if (bound == core::Bound::positive && !(*x > 0.0)) {
    throw UsageError(std::string(flag) + ": must be > 0, got " + single_quoted(text));
  }
  if (bound == core::Bound::non_negative && !(*x >= 0.0)) {
    throw UsageError(std::string(flag) + ": must be >= 0, got " + single_quoted(text));
  }
  return *x;
}

std::vector<double> parse_numbers(std::string_view flag, std::string_view text,
                                  std::initializer_list<std::size_t> counts) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    fields.push_back(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) {
      break;
    }
    start = comma + 1;
  }
  if (std::find(counts.begin(), counts.end(), fields.size()) == counts.end()) {
    throw UsageError(std::string(flag) + ": expected " + counts_text(counts) + " comma-separated numbers, got " +
                     std::to_string(fields.size()) + " in " + single_quoted(text));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::optional<double> x = to_double(fields[i]);
    if (!x || !std::isfinite(*x)) {
      throw UsageError(std::string(flag) + ": entry " + std::to_string(i + 1) + " of " + single_quoted(text) + ", " +
                       single_quoted(fields[i]) + ", is not a finite number");
    }
    out.push_back(*x);
  }
  return out;
}

long parse_integer(std::string_view flag, std::string_view text, long minimum) {
  long n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw UsageError(std::string(flag) + ": " + single_quoted(text) + " is not an integer");
  }
  if (n < minimum) {
    throw UsageError(std::string(flag) + ": must be >= " + std::to_string(minimum) + ", got " + single_quoted(text));
  }
  return n;
}

}  // namespace qvsim::cli
