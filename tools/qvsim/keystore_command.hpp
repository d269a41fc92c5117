#pragma once
// `qvsim keystore init DIR` and `qvsim keystore add DIR NAME [--role ROLE]`: the DDS Security
// keystore for `qvsim run --secure DIR` and the services' --secure (layout and grants in
// bus/security.hpp, how it is made in bus/keystore.hpp, docs/dds.md "Security").
//
// Exit codes: 0 done, 1 refused or failed (a keystore already there, an identity that exists, an
// unknown role, openssl or the file system failing; the message says which), 2 bad command line.
#include "cli/cli_args.hpp"

namespace qvsim::cli {

Verb add_keystore_command(Command qvsim);

}  // namespace qvsim::cli
