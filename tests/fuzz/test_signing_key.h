// The test secret key as an offline::SigningKey, for the tools and targets that sign with it
// (make_blob_seeds, blob_resealed_fuzz). Test-only: see README.md here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "offline/export/signing_key.h"
#include "tests/fuzz/test_key.h"

namespace acas::fuzz {

inline void check_key(bool condition) {
  if (!condition) {
    __builtin_trap();
  }
}

inline int hex_digit(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  return -1;
}

inline offline::SigningKey test_signing_key() {
  offline::SigningKey key;
  check_key(kTestSecretKeyHex.size() == 2 * key.secret.size());
  for (std::size_t i = 0; i < key.secret.size(); ++i) {
    const int hi = hex_digit(kTestSecretKeyHex[2 * i]);
    const int lo = hex_digit(kTestSecretKeyHex[2 * i + 1]);
    check_key(hi >= 0 && lo >= 0);
    key.secret[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  key.public_key = test_trusted_keys().keys[0];
  // libsodium's secret key ends with the public key.
  check_key(std::memcmp(key.secret.data() + 32, key.public_key.bytes.data(), 32) == 0);
  return key;
}

}  // namespace acas::fuzz
