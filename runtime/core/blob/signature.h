// Digest, key identity and signature check of the blob, on libsodium: the only library the
// flight code uses besides the C++ standard library, because cryptography is not written by hand.
// None of these functions allocates.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "runtime/core/config/capacities.h"

namespace acas::blob {

inline constexpr std::size_t kDigestBytes = 32;     // SHA-256
inline constexpr std::size_t kSignatureBytes = 64;  // Ed25519, detached
inline constexpr std::size_t kPublicKeyBytes = 32;
inline constexpr std::size_t kKeyIdBytes = 8;

using Digest = std::array<std::uint8_t, kDigestBytes>;
using KeyId = std::array<std::uint8_t, kKeyIdBytes>;

struct PublicKey {
  std::array<std::uint8_t, kPublicKeyBytes> bytes{};
};

// The keys the flight computer accepts weights from.
struct TrustedKeys {
  std::array<PublicKey, config::kMaxTrustedKeys> keys{};
  std::size_t count = 0;
};

// Must succeed before any other function here is used; safe to call repeatedly.
bool crypto_init();

Digest sha256(std::span<const std::uint8_t> bytes);

// First 8 bytes of SHA-256(public key): names the signing key in the blob header.
KeyId key_id(const PublicKey& key);

bool signature_valid(const Digest& digest, std::span<const std::uint8_t, kSignatureBytes> signature,
                     const PublicKey& key);

// A public key file holds the key as 64 hexadecimal digits, optionally followed by whitespace.
bool parse_public_key_hex(std::span<const char> text, PublicKey* key);

}  // namespace acas::blob
