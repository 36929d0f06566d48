// CRC-8/SAE-J1850 (polynomial 0x1D, init 0xFF, xor-out 0xFF, not reflected; check value 0x4B
// over "123456789"): the CRC of AUTOSAR E2E profile 1 and of every message in schemas/acas.dbc.
// Its non-zero init and xor-out make an all-zero frame (a stuck bus or a zeroed buffer) fail.
#pragma once

#include <cstdint>
#include <span>

namespace acas::can {

inline constexpr std::uint8_t kCrc8Polynomial = 0x1D;
inline constexpr std::uint8_t kCrc8Init = 0xFF;
inline constexpr std::uint8_t kCrc8XorOut = 0xFF;

// Running register form, so that a CRC can span several buffers: start from kCrc8Init, feed each
// buffer, then xor with kCrc8XorOut.
std::uint8_t crc8_update(std::uint8_t crc, std::span<const std::uint8_t> bytes);

// The complete CRC of one buffer.
std::uint8_t crc8_sae_j1850(std::span<const std::uint8_t> bytes);

}  // namespace acas::can
