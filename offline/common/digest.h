// SHA-256 digests as hex text: how manifests, study files and config hashes name a file or a
// config, so that two of them can be compared by eye and by string.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace acas::offline {

// Lower-case hex, two digits per byte.
std::string hex(std::span<const std::uint8_t> bytes);

// Throws std::runtime_error if libsodium cannot be initialised.
std::string sha256_hex(std::span<const std::uint8_t> bytes);
std::string sha256_hex(std::string_view text);

}  // namespace acas::offline
