#include "runtime/core/blob/signature.h"

#include <sodium.h>

namespace acas::blob {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  return -1;
}

bool is_space(char c) {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t';
}

}  // namespace

bool crypto_init() {
  return sodium_init() >= 0;
}

Digest sha256(std::span<const std::uint8_t> bytes) {
  Digest digest{};
  crypto_hash_sha256(digest.data(), bytes.data(), bytes.size());
  return digest;
}

KeyId key_id(const PublicKey& key) {
  const Digest digest = sha256(key.bytes);
  KeyId id{};
  for (std::size_t i = 0; i < kKeyIdBytes; ++i) {
    id[i] = digest[i];
  }
  return id;
}

bool signature_valid(const Digest& digest, std::span<const std::uint8_t, kSignatureBytes> signature,
                     const PublicKey& key) {
  return crypto_sign_verify_detached(signature.data(), digest.data(), digest.size(),
                                     key.bytes.data()) == 0;
}

bool parse_public_key_hex(std::span<const char> text, PublicKey* key) {
  if (text.size() < 2 * kPublicKeyBytes) {
    return false;
  }
  for (std::size_t i = 0; i < kPublicKeyBytes; ++i) {
    const int hi = hex_value(text[2 * i]);
    const int lo = hex_value(text[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      return false;
    }
    key->bytes[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  for (std::size_t i = 2 * kPublicKeyBytes; i < text.size(); ++i) {
    if (!is_space(text[i])) {
      return false;
    }
  }
  return true;
}

}  // namespace acas::blob
