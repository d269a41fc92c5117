#include "keystore_command.hpp"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "bus/keystore.hpp"
#include "bus/security.hpp"
#include "cli/cli_args.hpp"

namespace qvsim::cli {
namespace {

constexpr const char* kFooter =
    "Uses the openssl tool. Then: qvsim run --secure DIR (docs/dds.md, \"Security\").\n"
    "Exit codes: 0 done, 1 refused or failed, 2 bad command line.";

struct Flags final {
  std::optional<std::string> dir;
  std::optional<std::string> name;  // add
  std::optional<std::string> role;  // add
};

int init(const Flags& flags) {
  bus::init_keystore(*flags.dir);
  std::printf("qvsim keystore: made %s (CA, governance, identities:", flags.dir->c_str());
  for (const bus::Grant& g : bus::security_grants()) {
    std::printf(" %.*s", static_cast<int>(g.role.size()), g.role.data());
  }
  std::printf(")\n");
  return kExitOk;
}

int add(const Flags& flags) {
  const std::string role = flags.role.value_or(*flags.name);
  bus::add_identity(*flags.dir, *flags.name, role);
  std::printf("qvsim keystore: added identity %s (role %s) to %s\n", flags.name->c_str(), role.c_str(),
              flags.dir->c_str());
  return kExitOk;
}

}  // namespace

Verb add_keystore_command(Command qvsim) {
  Command app = add_command(qvsim, "keystore", "DDS Security keystore for run --secure: init DIR | add DIR NAME");
  app.footer(kFooter);
  app.require_subcommand();
  const auto flags = std::make_shared<Flags>();
  Command init_app = add_command(app, "init", "a CA, signed governance and an identity for every service");
  add_text(init_app, "DIR", flags->dir, "", "the keystore to make").required();
  Command add_app = add_command(app, "add", "one more identity NAME with role ROLE's permissions");
  add_text(add_app, "DIR", flags->dir, "", "the keystore").required();
  add_text(add_app, "NAME", flags->name, "", "the new identity").required();
  add_text(add_app, "--role", flags->role, "ROLE", "the grant the new identity gets (default: NAME itself)");
  return {app, [flags, init_app] {
            try {
              return init_app.parsed() ? init(*flags) : add(*flags);
            } catch (const bus::KeystoreError& e) {
              std::fprintf(stderr, "qvsim %s\n", e.what());  // what() starts with "keystore: "
              return kExitFailed;
            }
          }};
}

}  // namespace qvsim::cli
