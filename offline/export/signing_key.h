// Ed25519 signing keys for weight blobs. The secret key file is 128 hex digits (libsodium's
// 64-byte secret key: seed then public key), created with mode 0600; the public key file is 64 hex
// digits, the format the flight code reads (runtime/core/blob/signature.h).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>

#include "runtime/core/blob/signature.h"

namespace acas::offline {

struct SigningKey {
  std::array<std::uint8_t, 64> secret{};
  blob::PublicKey public_key;
};

SigningKey generate_signing_key();

// Writes PREFIX.key (secret, 0600) and PREFIX.pub; refuses to overwrite an existing secret key.
void write_key_files(const SigningKey& key, const std::filesystem::path& prefix);

SigningKey read_signing_key(const std::filesystem::path& path);
blob::PublicKey read_public_key(const std::filesystem::path& path);

}  // namespace acas::offline
