#include "keystore_command.hpp"

#include <cstdio>

#include "bus/keystore.hpp"
#include "bus/security.hpp"
#include "cli_args.hpp"

namespace qvsim::cli {
namespace {

constexpr FlagSpec kFlags[] = {
    {"--role", "ROLE", "add: the grant the new identity gets (default: NAME itself)"},
    {"--help", "", "this text"},
};

constexpr const char* kUsageHead =
    "usage: qvsim keystore init DIR                  CA, signed governance, and an identity for every\n"
    "                                                service (dynamics sensors estimator controller\n"
    "                                                recorder monitor operator)\n"
    "       qvsim keystore add DIR NAME [--role R]   one more identity NAME with role R's permissions\n"
    "Uses the openssl tool. Then: qvsim run --secure DIR (docs/dds.md, \"Security\").\n\nflags:\n";

int usage_error(const std::string& why) {
  std::fprintf(stderr, "qvsim keystore: %s\n%s%s", why.c_str(), kUsageHead, flags_help(kFlags).c_str());
  return 2;
}

}  // namespace

int run_keystore_command(std::span<const std::string> args) {
  std::vector<std::string> positional;
  std::vector<std::string> flags;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i].starts_with("-")) {
      flags.push_back(args[i]);
      if (args[i] == "--role" && i + 1 < args.size()) {
        flags.push_back(args[++i]);
      }
    } else {
      positional.push_back(args[i]);
    }
  }
  ParsedFlags parsed;
  try {
    parsed = ParsedFlags::parse(flags, kFlags);
  } catch (const UsageError& e) {
    return usage_error(e.what());
  }
  if (parsed.has("--help")) {
    std::fputs(kUsageHead, stdout);
    std::fputs(flags_help(kFlags).c_str(), stdout);
    return 0;
  }
  const std::string verb = positional.empty() ? "" : positional.front();
  try {
    if (verb == "init") {
      if (positional.size() != 2 || parsed.has("--role")) {
        return usage_error("expected: keystore init DIR");
      }
      bus::init_keystore(positional[1]);
      std::printf("qvsim keystore: made %s (CA, governance, identities:", positional[1].c_str());
      for (const bus::Grant& g : bus::security_grants()) {
        std::printf(" %.*s", static_cast<int>(g.role.size()), g.role.data());
      }
      std::printf(")\n");
      return 0;
    }
    if (verb == "add") {
      if (positional.size() != 3) {
        return usage_error("expected: keystore add DIR NAME [--role ROLE]");
      }
      const std::string role = parsed.value("--role").value_or(positional[2]);
      bus::add_identity(positional[1], positional[2], role);
      std::printf("qvsim keystore: added identity %s (role %s) to %s\n", positional[2].c_str(), role.c_str(),
                  positional[1].c_str());
      return 0;
    }
  } catch (const bus::KeystoreError& e) {
    std::fprintf(stderr, "qvsim %s\n", e.what());  // what() starts with "keystore: "
    return 1;
  }
  return usage_error(verb.empty() ? "no subcommand given (init or add)" : "unknown subcommand '" + verb + "'");
}

}  // namespace qvsim::cli
