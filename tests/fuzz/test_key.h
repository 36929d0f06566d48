// The fuzzers' FIXED test-only Ed25519 key pair (see README.md here: it signs nothing but the
// seed corpus, and the secret is committed so that the seeds can be regenerated and the
// re-sealing fuzzer can sign mutated blobs). The same key is in test_key.key / test_key.pub.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "runtime/core/blob/signature.h"

namespace acas::fuzz {

inline constexpr std::string_view kTestPublicKeyHex =
    "6696e899d451faffeeb46bf6987573534ba2f380be9fc0da120ffed1f6d97151";
inline constexpr std::string_view kTestSecretKeyHex =
    "d41b896afe2206b4b0c9bf50397427e522913cdfdfcbd0f164016b8e85eda20d"
    "6696e899d451faffeeb46bf6987573534ba2f380be9fc0da120ffed1f6d97151";

// The trusted set the fuzzed loader accepts: the test public key only. Aborts if the constant
// above is damaged, so that no fuzzer silently runs against an empty trust set.
inline blob::TrustedKeys test_trusted_keys() {
  blob::TrustedKeys trusted;
  if (!blob::parse_public_key_hex(std::span(kTestPublicKeyHex.data(), kTestPublicKeyHex.size()),
                                  &trusted.keys[0])) {
    __builtin_trap();
  }
  trusted.count = 1;
  return trusted;
}

}  // namespace acas::fuzz
