// Compile-time capacities of the flight code. Every fixed-size buffer in runtime/ is sized from
// this one header (F Prime's config-header rule), so a reviewer sees the whole memory budget here.
#pragma once

#include <cstddef>
#include <cstdint>

namespace acas::config {

// MLP shape limits: the paper's network is 25 -> 7 x 512 -> 9, i.e. 8 weight layers.
inline constexpr std::size_t kMaxLayers = 8;   // weight layers (hidden + output)
inline constexpr std::size_t kMaxWidth = 512;  // any layer's input or output count
inline constexpr std::size_t kMaxBatch = 64;   // inputs per inference call (intruders, lockstep)

// Intruder tracks the flight computer holds at once; all of them go through one batched inference.
inline constexpr std::size_t kMaxIntruders = 32;
// Network rows per intruder and cycle: the track now and, when the blob carries a look-ahead
// horizon, the track projected ahead (core/lookahead).
inline constexpr std::size_t kMaxRowsPerIntruder = 2;
static_assert(kMaxIntruders * kMaxRowsPerIntruder <= kMaxBatch,
              "one inference call must hold every row of every tracked intruder");

// Weight blob limits.
inline constexpr std::size_t kMaxGoldenVectors = 16;
inline constexpr std::size_t kMaxManifestBytes = std::size_t{16} * 1024;
inline constexpr std::size_t kMaxTrustedKeys = 4;

// CAN receive filters (id, mask) one transport holds: the identifiers the flight code consumes.
inline constexpr std::size_t kMaxCanFilters = 16;

// Optimized kernels pack weights in blocks of 16 output rows x 4 int8 (or 2 int16) inputs (see
// mlp/kernel.h); the
// arena budget below holds the largest network in that layout plus per-row parameters and the
// two ping-pong activation buffers.
inline constexpr std::size_t kRowBlock = 16;
inline constexpr std::size_t kColBlock = 4;
// Precision::kInt16 blocks: 16 rows x 2 int16 inputs, the same 64 bytes.
inline constexpr std::size_t kColBlock16 = 2;
// Bytes of the widest weight and activation element (int16 in Precision::kInt16).
inline constexpr std::size_t kMaxElementBytes = 2;
inline constexpr std::size_t kAlignment = 64;

constexpr std::size_t round_up(std::size_t value, std::size_t multiple) {
  return (value + multiple - 1) / multiple * multiple;
}

inline constexpr std::size_t kMaxPackedWeightBytes =
    kMaxLayers * round_up(kMaxWidth, kRowBlock) * round_up(kMaxWidth, kColBlock) * kMaxElementBytes;
// bias, multiplier, shift (int32 each) and output scale/offset (float) per row, per layer.
inline constexpr std::size_t kMaxRowParamBytes =
    kMaxLayers * 5 * 4 * round_up(kMaxWidth, kRowBlock) + kMaxLayers * 5 * kAlignment;
inline constexpr std::size_t kActivationRowBytes =
    round_up(kMaxWidth * kMaxElementBytes, kAlignment);
inline constexpr std::size_t kMaxActivationBytes = 2 * kMaxBatch * kActivationRowBytes;
inline constexpr std::size_t kMaxAccumulatorBytes = kMaxBatch * kMaxWidth * 4;

// Arena bytes that hold any network within the limits above; the engine checks the actual need.
inline constexpr std::size_t kArenaBytes = kMaxPackedWeightBytes + kMaxRowParamBytes +
                                           kMaxActivationBytes + kMaxAccumulatorBytes +
                                           kMaxLayers * 4 * kAlignment;

}  // namespace acas::config
