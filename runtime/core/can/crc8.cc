#include "runtime/core/can/crc8.h"

#include <array>
#include <cstddef>

namespace acas::can {

namespace {

// One byte of the MSB-first shift register, precomputed: 256 bytes, built at compile time.
constexpr std::array<std::uint8_t, 256> make_table() {
  std::array<std::uint8_t, 256> table{};
  for (std::size_t byte = 0; byte < table.size(); ++byte) {
    auto crc = static_cast<std::uint8_t>(byte);
    for (int bit = 0; bit < 8; ++bit) {
      const bool top = (crc & 0x80U) != 0;
      crc = static_cast<std::uint8_t>(crc << 1U);
      if (top) {
        crc = static_cast<std::uint8_t>(crc ^ kCrc8Polynomial);
      }
    }
    table[byte] = crc;
  }
  return table;
}

constexpr std::array<std::uint8_t, 256> kTable = make_table();

}  // namespace

std::uint8_t crc8_update(std::uint8_t crc, std::span<const std::uint8_t> bytes) {
  for (const std::uint8_t byte : bytes) {
    crc = kTable[static_cast<std::uint8_t>(crc ^ byte)];
  }
  return crc;
}

std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes) {
  return static_cast<std::uint8_t>(crc8_update(kCrc8Init, bytes) ^ kCrc8XorOut);
}

}  // namespace acas::can
