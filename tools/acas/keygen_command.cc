#include <iostream>

#include "offline/export/signing_key.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {

void add_keygen_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("keygen", "Create an Ed25519 signing key pair for weight blobs");
  auto prefix = std::make_shared<std::string>();
  cmd->add_option("-o,--output", *prefix, "Writes PREFIX.key (secret, mode 0600) and PREFIX.pub")
      ->required();
  cmd->callback([prefix] {
    const offline::SigningKey key = offline::generate_signing_key();
    offline::write_key_files(key, *prefix);
    std::cout << "wrote " << *prefix << ".key and " << *prefix << ".pub (key id "
              << hex(blob::key_id(key.public_key)) << ")\n";
  });
}

}  // namespace acas::cli
