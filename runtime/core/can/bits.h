// Little-endian (Intel) signal packing: a classic CAN payload read as one 64-bit little-endian
// word, in which a DBC signal "start|length@1" is simply bits start .. start+length-1. Frames
// shorter than 8 bytes read as if zero-padded, which is what Frame guarantees past its dlc.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/core/can/frame.h"

namespace acas::can::bits {

constexpr std::uint64_t mask(unsigned length) {
  return length >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << length) - 1;
}

// Bits start .. start+length-1 of a word, as a mask in place.
constexpr std::uint64_t field_mask(unsigned start, unsigned length) {
  return mask(length) << start;
}

constexpr std::uint64_t extract(std::uint64_t word, unsigned start, unsigned length) {
  return (word >> start) & mask(length);
}

constexpr std::uint64_t insert(std::uint64_t word, unsigned start, unsigned length,
                               std::uint64_t value) {
  return (word & ~field_mask(start, length)) | ((value & mask(length)) << start);
}

// Two's complement value of the low `length` bits (1 .. 64).
constexpr std::int64_t sign_extend(std::uint64_t raw, unsigned length) {
  const std::uint64_t sign = std::uint64_t{1} << (length - 1);
  return static_cast<std::int64_t>((raw ^ sign) - sign);
}

// Bytes 0 .. dlc-1 (at most 8) of the frame as a little-endian word.
constexpr std::uint64_t load(const Frame& frame) {
  std::uint64_t word = 0;
  const std::size_t n = frame.dlc < kMaxDataBytes ? frame.dlc : kMaxDataBytes;
  for (std::size_t i = 0; i < n; ++i) {
    word |= std::uint64_t{frame.data[i]} << (8 * i);
  }
  return word;
}

// Writes the low `dlc` bytes of the word as the frame's data; the bytes past dlc become zero.
constexpr void store(std::uint64_t word, std::uint8_t dlc, Frame& frame) {
  for (std::size_t i = 0; i < kMaxDataBytes; ++i) {
    frame.data[i] = i < dlc ? static_cast<std::uint8_t>(word >> (8 * i)) : std::uint8_t{0};
  }
  frame.dlc = dlc;
}

}  // namespace acas::can::bits
