#include "offline/common/digest.h"

#include <stdexcept>

#include "runtime/core/blob/signature.h"

namespace acas::offline {

std::string hex(std::span<const std::uint8_t> bytes) {
  static constexpr std::string_view kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (const std::uint8_t b : bytes) {
    out += kDigits[b >> 4];
    out += kDigits[b & 15];
  }
  return out;
}

std::string sha256_hex(std::span<const std::uint8_t> bytes) {
  if (!blob::crypto_init()) {
    throw std::runtime_error("libsodium failed to initialise");
  }
  return hex(blob::sha256(bytes));
}

std::string sha256_hex(std::string_view text) {
  return sha256_hex({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

}  // namespace acas::offline
