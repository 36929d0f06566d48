// One classic CAN frame as the flight code sees it: what the codec encodes and decodes and what a
// transport (runtime/platform) sends and receives. Every message in schemas/acas.dbc uses 29-bit
// identifiers (extended frame format), so a Frame carries no format flag: a transport drops
// standard-format, remote and CAN FD frames before they reach the core and counts them.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace acas::can {

inline constexpr std::uint32_t kMaxExtendedId = 0x1FFF'FFFFU;  // 29 bits
inline constexpr std::size_t kMaxDataBytes = 8;                // classic CAN

struct Frame {
  std::uint32_t id = 0;  // 0 .. kMaxExtendedId
  std::uint8_t dlc = 0;  // 0 .. kMaxDataBytes; bytes past dlc are zero
  std::array<std::uint8_t, kMaxDataBytes> data{};
};

}  // namespace acas::can
