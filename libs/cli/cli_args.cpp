#include "cli/cli_args.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <system_error>

#include <CLI/CLI.hpp>

namespace qvsim::cli {
namespace {

// Not "quoted": std::quoted (<iomanip>) would win the overload by ADL for a std::string argument.
std::string single_quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string counts_text(const std::vector<std::size_t>& counts) {
  std::string out;
  for (std::size_t n : counts) {
    out += (out.empty() ? "" : " or ") + std::to_string(n);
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

std::vector<double> parse_numbers(const std::string& flag, std::string_view text,
                                  const std::vector<std::size_t>& counts) {
  std::vector<std::string_view> fields;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    fields.push_back(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) {
      break;
    }
    start = comma + 1;
  }
  if (std::find(counts.begin(), counts.end(), fields.size()) == counts.end()) {
    throw UsageError(flag, "expected " + counts_text(counts) + " comma-separated numbers, got " +
                                         std::to_string(fields.size()) + " in " + single_quoted(text));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::optional<double> x = to_double(fields[i]);
    if (!x || !std::isfinite(*x)) {
      throw UsageError(flag, "entry " + std::to_string(i + 1) + " of " + single_quoted(text) + ", " +
                                           single_quoted(fields[i]) + ", is not a finite number");
    }
    out.push_back(*x);
  }
  return out;
}

long parse_integer(const std::string& flag, std::string_view text, long minimum, long maximum) {
  long n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw UsageError(flag, single_quoted(text) + " is not an integer");
  }
  if (n < minimum) {
    throw UsageError(flag, "must be >= " + std::to_string(minimum) + ", got " + single_quoted(text));
  }
  if (n > maximum) {
    throw UsageError(flag, "must be <= " + std::to_string(maximum) + ", got " + single_quoted(text));
  }
  return n;
}

/// `flag VALUE` whose text `parse` turns into the value stored in `out`.
/// A UsageError becomes CLI11's ValidationError (the same text), so that the parser stops on it.
template <typename T, typename Parse>
Flag add_parsed(Command app, const std::string& flag, std::optional<T>& out, const std::string& value_name,
                const std::string& help, Parse parse) {
  const auto store = [&out, flag, value_name, parse](const std::string& text) {
    // CLI11 takes the next word as the value even when it is another flag ("--dt --duration 1"):
    // a value forgotten, so refused as missing (negative numbers still pass).
    if (text.starts_with("--")) {
      throw CLI::ValidationError(flag, "missing value " + value_name);
    }
    try {
      out = parse(text);
    } catch (const UsageError& e) {
      throw CLI::ValidationError(e.what());
    }
  };
  return Flag(app.app().add_option_function<std::string>(flag, store, help)->type_name(value_name));
}

// The subcommands the command line selected, outermost first: {qvsim, propagate}, {qvsim, hosts, up}.
std::vector<const CLI::App*> selected(const CLI::App& qvsim) {
  std::vector<const CLI::App*> chain{&qvsim};
  for (std::vector<CLI::App*> next = qvsim.get_subcommands(); !next.empty(); next = next.front()->get_subcommands()) {
    chain.push_back(next.front());
  }
  return chain;
}

std::string command_names(const CLI::App& app) {
  std::string out;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App* s) { return !s->get_group().empty(); })) {
    out += (out.empty() ? "" : ", ") + sub->get_name();
  }
  return out;
}

bool has_commands(const CLI::App& app) { return !command_names(app).empty(); }

/// A flag or positional given more than once (CLI11 takes the last switch silently, and says
/// "At Most 1 required but received 2" for a value).
const CLI::Option* repeated(std::span<const CLI::App* const> chain) {
  for (const CLI::App* app : chain) {
    for (const CLI::Option* opt : app->get_options()) {
      if (opt->count() > 1) {
        return opt;
      }
    }
  }
  return nullptr;
}

/// What was wrong, as "FLAG: reason" in qvsim's words where CLI11's differ (the tests and docs
/// use them: "--dt: missing value SECONDS", "--bogus: unknown flag"), CLI11's own message
/// otherwise. CLI11's exceptions do not say which option failed, so that is read from the
/// parser's state.
std::string describe(std::span<const CLI::App* const> chain, const CLI::ParseError& e, std::string_view last_arg) {
  // Words no verb knows: CLI11 reports them last (ExtrasError), after a missing requirement,
  // which they may well explain ("qvsim frobnicate": no command given), so they come first.
  const bool after_parsing = dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr ||
                             dynamic_cast<const CLI::RequiredError*>(&e) != nullptr;
  for (std::size_t i = 0; after_parsing && i < chain.size(); ++i) {
    const std::vector<std::string> left = chain[i]->remaining();
    if (left.empty()) {
      continue;
    }
    const std::string& word = left.front();
    const bool command_expected = has_commands(*chain[i]) && i + 1 == chain.size();
    const bool top_of_verbs = i == 0 && has_commands(*chain[0]);  // a service binary has no commands
    if (top_of_verbs || (command_expected && !word.starts_with("-"))) {
      return "unknown command " + single_quoted(word) + (i == 0 ? "" : " (" + command_names(*chain[i]) + ")");
    }
    if (word.starts_with("-")) {
      return word.substr(0, word.find('=')) + ": unknown flag";
    }
    return "unexpected argument " + single_quoted(word);
  }
  if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr) {
    for (const CLI::App* app : chain) {
      for (const CLI::Option* opt : app->get_options()) {
        if (opt->get_required() && opt->count() == 0) {
          return opt->get_name() + ": required";
        }
      }
    }
    if (has_commands(*chain.back())) {  // require_subcommand(1)
      return chain.size() == 1 ? "no command given" : "no command given (" + command_names(*chain.back()) + ")";
    }
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) {
    if (const CLI::Option* opt = repeated(chain)) {
      return opt->get_name() + ": given more than once";
    }
    // Otherwise the command line ended where a value was due, so the last word is the flag.
    const std::string flag(last_arg.substr(0, last_arg.find('=')));
    for (const CLI::App* app : chain) {
      if (const CLI::Option* opt = app->get_option_no_throw(flag)) {
        return opt->get_name() + ": missing value " + opt->get_type_name();
      }
    }
  }
  return e.what();
}

int usage_error(std::span<const CLI::App* const> chain, const std::string& message) {
  const std::string& program = chain.front()->get_name();
  if (chain.size() == 1) {
    std::fprintf(stderr, "%s: %s\n%s", program.c_str(), message.c_str(), chain.front()->help().c_str());
    return kExitBadInput;
  }
  std::string command = program;
  for (const CLI::App* app : chain.subspan(1)) {
    command += " " + app->get_name();
  }
  std::fprintf(stderr, "%s %s: %s\n(see %s --help)\n", program.c_str(), chain[1]->get_name().c_str(), message.c_str(),
               command.c_str());
  return kExitBadInput;
}

/// The help's headings and layout, the same for every program.
void configure_help(CLI::App& program) {
  const std::shared_ptr<CLI::FormatterBase> formatter = program.get_formatter();
  formatter->label("Usage", "usage");
  formatter->label("OPTIONS", "flags");
  formatter->label("SUBCOMMAND", "COMMAND");
  formatter->label("Positionals", "arguments");
  formatter->label("REQUIRED", "(required)");
  formatter->column_width(34);
  program.option_defaults()->group("flags");
  program.set_help_flag("-h,--help", "this text");
}

void configure_verbs(CLI::App& program) {
  program.require_subcommand(1);
  program.group("commands");  // the heading the subcommands inherit
  configure_help(program);
  // `qvsim help` is `qvsim --help`: unlisted, and silent (not a selected subcommand) so that the
  // help printed is qvsim's, not its own.
  program.add_subcommand("help")->group("")->silent()->parse_complete_callback([] { throw CLI::CallForHelp(); });
}

}  // namespace

int run_command_line(const std::string& program, const std::string& description, const std::string& footer,
                     std::span<const VerbFactory> factories, int argc, const char* const* argv) {
  CLI::App qvsim(description, program);
  configure_verbs(qvsim);
  std::vector<Verb> verbs;
  for (const VerbFactory factory : factories) {
    verbs.push_back(factory(Command(&qvsim)));
  }
  qvsim.footer(footer);
  const std::string_view last_arg = argc > 1 ? argv[argc - 1] : "";
  try {
    qvsim.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(qvsim.help().c_str(), stdout);  // the help of the (sub)command it was asked of
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    const std::vector<const CLI::App*> chain = selected(qvsim);
    return usage_error(chain, describe(chain, e, last_arg));
  }
  const std::vector<const CLI::App*> chain = selected(qvsim);
  if (const CLI::Option* opt = repeated(chain)) {
    return usage_error(chain, opt->get_name() + ": given more than once");
  }
  const auto verb = std::find_if(verbs.begin(), verbs.end(), [&](const Verb& v) { return v.command.parsed(); });
  try {
    return verb->run();
  } catch (const UsageError& e) {
    return usage_error(chain, e.what());
  } catch (const std::exception& e) {
    // The verbs report expected failures themselves; this is the last line of defence.
    std::fprintf(stderr, "%s %s: unexpected error: %s\n", program.c_str(), verb->command.name().c_str(), e.what());
    return kExitFailed;
  }
}

std::string parse_program(const std::string& program, const std::string& description, const std::string& footer,
                          const std::function<void(Command)>& declare, int argc, const char* const* argv) {
  CLI::App app(description, program);
  configure_help(app);
  declare(Command(&app));
  app.footer(footer);
  const std::string_view last_arg = argc > 1 ? argv[argc - 1] : "";
  const std::vector<const CLI::App*> chain{&app};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    return app.help();
  } catch (const CLI::ParseError& e) {
    throw UsageError(describe(chain, e, last_arg));
  }
  if (const CLI::Option* opt = repeated(chain)) {
    throw UsageError(opt->get_name(), "given more than once");
  }
  return "";
}

int report_usage_error(const std::string& program, const UsageError& e) {
  std::fprintf(stderr, "%s: %s\n(see %s --help)\n", program.c_str(), e.what(), program.c_str());
  return kExitBadInput;
}

Flag& Flag::required() {
  option_->required();
  return *this;
}

void Command::footer(const std::string& text) { app_->footer(text); }
void Command::require_subcommand() { app_->require_subcommand(1); }
void Command::fallthrough() { app_->fallthrough(); }
bool Command::parsed() const { return app_->parsed(); }
const std::string& Command::name() const { return app_->get_name(); }

Command add_command(Command parent, const std::string& name, const std::string& description) {
  CLI::App* command = parent.app().add_subcommand(name, description);
  // A subcommand makes its help flag before it copies the parent's option defaults: again, so
  // that it is listed with the other flags.
  command->set_help_flag("-h,--help", "this text");
  return Command(command);
}

Flag add_switch(Command app, const std::string& flag, bool& out, const std::string& help) {
  return Flag(app.app().add_flag(flag, out, help));
}

Flag add_text(Command app, const std::string& flag, std::optional<std::string>& out,
                      const std::string& value_name, const std::string& help) {
  return add_parsed(app, flag, out, value_name, help, [](const std::string& text) { return text; });
}

Flag add_number(Command app, const std::string& flag, std::optional<double>& out, core::Bound bound,
                        const std::string& value_name, const std::string& help) {
  return add_parsed(app, flag, out, value_name, help,
                    [flag, bound](const std::string& text) { return parse_number(flag, text, bound); });
}

Flag add_numbers(Command app, const std::string& flag, std::optional<std::vector<double>>& out,
                         std::initializer_list<std::size_t> counts, const std::string& value_name,
                         const std::string& help) {
  return add_parsed(app, flag, out, value_name, help, [flag, counts = std::vector<std::size_t>(counts)](const std::string& text) {
    return parse_numbers(flag, text, counts);
  });
}

Flag add_integer(Command app, const std::string& flag, std::optional<long>& out, long minimum,
                         long maximum, const std::string& value_name, const std::string& help) {
  return add_parsed(app, flag, out, value_name, help, [flag, minimum, maximum](const std::string& text) {
    return parse_integer(flag, text, minimum, maximum);
  });
}

double parse_number(const std::string& flag, std::string_view text, core::Bound bound) {
  const std::optional<double> x = to_double(text);
  if (!x) {
    throw UsageError(flag, single_quoted(text) + " is not a number");
  }
  if (!std::isfinite(*x)) {
    throw UsageError(flag, "must be finite, got " + single_quoted(text));
  }
  if (bound == core::Bound::positive && !(*x > 0.0)) {
    throw UsageError(flag, "must be > 0, got " + single_quoted(text));
  }
  if (bound == core::Bound::non_negative && !(*x >= 0.0)) {
    throw UsageError(flag, "must be >= 0, got " + single_quoted(text));
  }
  return *x;
}

}  // namespace qvsim::cli
