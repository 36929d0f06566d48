// Armv8.2-A dot-product kernel (SDOT, FEAT_DotProd): compiled with -march=armv8.2-a+dotprod and
// only called after dispatch has seen HWCAP_ASIMDDP. Design note: README.md here.
//
// A 64-byte block of the packed layout (kernels/packed_layout.h) is four registers w[j]; lane i
// of w[j] is row 4j+i's four weights of the group. SDOT by element multiplies each lane's four
// int8 weights with the group's four int8 inputs (one 32-bit lane of a 16-byte input load) and
// adds the four products to that lane's int32 accumulator: one instruction per 4 rows x 4 inputs.
// Signed x signed: uint8 inputs (hidden layers' ReLU outputs, [0, 255]) are fed as
// x ^ 0x80 = x - 128 in [-128, 127], and the shared prepare added 128 * rowsum(W) to the bias;
// int8 inputs (first layer) are fed unchanged. Every partial sum (corrected bias plus products)
// is below 2^25 in magnitude, so int32 never wraps and the result is the reference's accumulator
// bit for bit, whatever the summation order.
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/kernel_registry.h"
#include "runtime/core/mlp/kernels/neon/neon_common.h"
#include "runtime/core/mlp/kernels/packed_layout.h"

#if !defined(__ARM_FEATURE_DOTPROD)
#error "needs the dot-product extension: -march=armv8.2-a+dotprod (runtime/CMakeLists.txt)"
#endif

namespace acas::mlp {
namespace {

using packed::kBlockBytes;

// Batch rows that share each loaded weight block: 4 rows x 4 accumulators = 16 registers, plus
// 4 for the block and 4 for the inputs, within the 32 vector registers without spilling.
constexpr int kTileRows = 4;

using neon::Tile;

// Accumulators of one batch row: acc[j] lanes are rows 4j..4j+3 of the row block. A tile of one
// row (batch 1, or the last row of an odd batch) has only these four dependency chains, each
// fed every group, so it gets a second set (odd groups go there) to keep the SDOT pipeline full.
template <std::size_t kRows>
struct Accumulators {
  static constexpr bool kSplit = kRows == 1;
  int32x4_t acc[kRows][4];
  int32x4_t odd[4];  // used only when kSplit
};

// One group g, already in lane kLane of `four[r]` for each tile row. kOdd selects the second
// accumulator set of a one-row tile.
template <std::size_t kRows, int kLane, bool kOdd>
void group_lane(const std::int8_t* w, const int8x16_t (&four)[kRows], Accumulators<kRows>& a) {
  for (std::size_t j = 0; j < 4; ++j) {
    const int8x16_t wj = vld1q_s8(w + j * 16);
    for (std::size_t r = 0; r < kRows; ++r) {
      if constexpr (Accumulators<kRows>::kSplit && kOdd) {
        a.odd[j] = vdotq_laneq_s32(a.odd[j], wj, four[r], kLane);
      } else {
        a.acc[r][j] = vdotq_laneq_s32(a.acc[r][j], wj, four[r], kLane);
      }
    }
  }
}

// The dot product for neon::Kernel (neon/neon_common.h): out[r][j] = bias + W x for rows
// 4j..4j+3 of the row block, batch row r of the tile. The 0..3 batch rows left after the full
// tiles get a tile of their own size (tile_driver.h).
struct Dot {
  template <std::size_t kRows>
  static void dot_tile(const Tile& t, const std::int32_t* bias, int32x4_t (&out)[kRows][4]);
};

template <std::size_t kRows>
void Dot::dot_tile(const Tile& t, const std::int32_t* bias, int32x4_t (&out)[kRows][4]) {
  Accumulators<kRows> a;  // NOLINT(cppcoreguidelines-pro-type-member-init): all set below
  for (std::size_t j = 0; j < 4; ++j) {
    const int32x4_t b = vld1q_s32(bias + j * 4);
    for (std::size_t r = 0; r < kRows; ++r) {
      a.acc[r][j] = b;
    }
    a.odd[j] = vdupq_n_s32(0);
  }
  const std::int8_t* w = t.weights;
  std::size_t g = 0;
  const uint8x16_t flip = vdupq_n_u8(t.flip);
  // Four groups per 16-byte input load; the load stays inside the round_up(inputs, 4) bytes the
  // contract lets a kernel read, because all four groups exist. One EOR per load applies the
  // x - 128 of uint8 inputs (a no-op XOR with 0 for int8 inputs).
  for (; g + 4 <= t.groups; g += 4) {
    int8x16_t four[kRows];
    for (std::size_t r = 0; r < kRows; ++r) {
      four[r] = vreinterpretq_s8_u8(veorq_u8(vld1q_u8(t.x + r * t.x_stride + g * 4), flip));
    }
    group_lane<kRows, 0, false>(w, four, a);
    group_lane<kRows, 1, true>(w + kBlockBytes, four, a);
    group_lane<kRows, 2, false>(w + 2 * kBlockBytes, four, a);
    group_lane<kRows, 3, true>(w + 3 * kBlockBytes, four, a);
    w += 4 * kBlockBytes;
  }
  // At most three groups left: 4 input bytes each, XORed with the flip, put in lane 0 (memcpy:
  // byte rows, any alignment).
  const std::uint32_t flip4 = std::uint32_t{t.flip} * 0x01010101U;
  for (; g < t.groups; ++g) {
    int8x16_t four[kRows];
    for (std::size_t r = 0; r < kRows; ++r) {
      std::uint32_t bytes = 0;
      std::memcpy(&bytes, t.x + r * t.x_stride + g * 4, sizeof bytes);
      four[r] = vreinterpretq_s8_u32(vdupq_n_u32(bytes ^ flip4));
    }
    group_lane<kRows, 0, false>(w, four, a);
    w += kBlockBytes;
  }
  for (std::size_t r = 0; r < kRows; ++r) {
    for (std::size_t j = 0; j < 4; ++j) {
      out[r][j] = Accumulators<kRows>::kSplit ? vaddq_s32(a.acc[r][j], a.odd[j]) : a.acc[r][j];
    }
  }
}

using NeonDot = neon::Kernel<Dot, kTileRows>;

}  // namespace

// Same packed layout and the same x ^ 0x80 input offset as the baseline kernel, so its prepare
// (compiled for the baseline, see neon/neon_common.h), bias correction included, is used
// unchanged. Precision::kInt16 is the baseline kernel's whole: SDOT is 8-bit only, so there is no
// dot-product variant of the 16-bit code (neon/neon_common.h).
const KernelOps kNeonDotKernel{KernelId::kNeonDot,
                               neon::weight_bytes,
                               neon::prepare,
                               tile_driver::hidden_layer<NeonDot>,
                               tile_driver::output_layer<NeonDot>,
                               neon::weight_bytes16,
                               neon::prepare16,
                               neon::hidden_layer16,
                               neon::output_layer16};

}  // namespace acas::mlp
