// Baseline Armv8-A Advanced SIMD kernel: runs on every AArch64 CPU (NEON is mandatory there), so
// it is the fallback when the dot-product extension is missing. Design note: README.md here.
//
// Per 4-input group of the packed layout (kernels/packed_layout.h) one 64-byte block holds the
// weights of 16 output rows, four NEON registers w[j] of 4 rows x 4 inputs each. The group's four
// input bytes are replicated to all four 32-bit lanes of a register, so that byte r*4+k of w[j]
// meets input k. SMULL/SMLAL multiply int8 halves into int16 lanes; SADALP adds adjacent int16
// pairs into int32 accumulators. uint8 inputs (hidden layers' ReLU outputs, [0, 255]) are fed as
// x ^ 0x80 = x - 128 in [-128, 127], and prepare added 128 * rowsum(W) to the bias; int8 inputs
// (first layer) are fed as they are. Every step is exact (see the bounds at each step), and
// integer addition is associative, so the order of the sums does not matter: the result is the
// reference's accumulator bit for bit.
#include <arm_neon.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/kernel_registry.h"
#include "runtime/core/mlp/kernels/neon/neon_common.h"
#include "runtime/core/mlp/kernels/packed_layout.h"

namespace acas::mlp {

namespace neon {

std::size_t weight_bytes(std::uint16_t inputs, std::uint16_t outputs) {
  return packed::weight_bytes(inputs, outputs);
}

void prepare(const LayerView& src, bool signed_inputs, std::int8_t* weights, std::int32_t* bias) {
  packed::pack_weights(src, weights);
  // int8 inputs go to the signed multiply unchanged: no correction. uint8 inputs go in as
  // x - 128, so the bias gets + 128 * rowsum(W): sum (x - 128) w + 128 sum w = sum x w.
  // |128 * rowsum| <= 128 * 127 * kMaxWidth < 2^23, so the corrected bias stays below 2^25.
  packed::copy_bias(src, signed_inputs ? 0 : kUnsignedInputOffset, bias);
}

namespace {

// Four rows of requantize_relu (requantize.h), in int32 lanes saturated to the int32 maximum.
// - max(acc, 0): the fused ReLU; a nonpositive accumulator gives 0 in the reference, and
//   0 * m rounded is 0 here too (0 + 2^(s-1) < 2^s).
// - SMULL: 0 <= acc < 2^31 and 0 <= multiplier < 2^31, so the int64 product is exact, < 2^62.
// - SRSHL by -s (s in [kMinShift, kMaxShift] = [1, 62]): the architecture defines it as
//   (p + 2^(s-1)) >> s computed without intermediate overflow, which is exactly the reference's
//   rounding for p >= 0 (the reference's own sum stays below 2^63 under kMaxAbsBias).
// - SQXTN to int32: values are >= 0, so saturation only clamps large results, which the next
//   saturating narrows would clamp to 255 anyway.
int32x4_t requantize4(int32x4_t acc, const std::int32_t* multiplier, const std::int32_t* shift) {
  const int32x4_t positive = vmaxq_s32(acc, vdupq_n_s32(0));
  const int32x4_t m = vld1q_s32(multiplier);
  const int32x4_t right = vnegq_s32(vld1q_s32(shift));  // negative count: rounding right shift
  int64x2_t lo = vmull_s32(vget_low_s32(positive), vget_low_s32(m));
  int64x2_t hi = vmull_high_s32(positive, m);
  lo = vrshlq_s64(lo, vmovl_s32(vget_low_s32(right)));
  hi = vrshlq_s64(hi, vmovl_high_s32(right));
  return vcombine_s32(vqmovn_s64(lo), vqmovn_s64(hi));
}

}  // namespace

void requantize_store16(int32x4_t a0, int32x4_t a1, int32x4_t a2, int32x4_t a3,
                        const std::int32_t* multiplier, const std::int32_t* shift,
                        std::uint8_t* y) {
  const int32x4_t r0 = requantize4(a0, multiplier + 0, shift + 0);
  const int32x4_t r1 = requantize4(a1, multiplier + 4, shift + 4);
  const int32x4_t r2 = requantize4(a2, multiplier + 8, shift + 8);
  const int32x4_t r3 = requantize4(a3, multiplier + 12, shift + 12);
  // All values are >= 0. SQXTN int32 -> int16 gives min(value, 32767); SQXTUN int16 -> uint8
  // (signed in, unsigned saturation) then gives min(value, 255) = kMaxActivation, the
  // reference's saturation.
  const int16x8_t h01 = vqmovn_high_s32(vqmovn_s32(r0), r1);
  const int16x8_t h23 = vqmovn_high_s32(vqmovn_s32(r2), r3);
  vst1q_u8(y, vqmovun_high_s16(vqmovun_s16(h01), h23));
}

}  // namespace neon

namespace {

using packed::kBlockBytes;

// Batch rows that share each loaded weight block: 2 rows x 8 accumulators = 16 of the 32 vector
// registers, leaving room for the weights, the replicated inputs and the products.
constexpr int kTileRows = 2;

using neon::Tile;

// Partial sums of one batch row: lo[j] lanes are (row 4j, inputs k0+k1), (4j, k2+k3),
// (4j+1, k0+k1), (4j+1, k2+k3); hi[j] the same for rows 4j+2 and 4j+3. Eight independent
// accumulators, so even batch 1 keeps several SADALP chains in flight.
struct Partial {
  int32x4_t lo[4];
  int32x4_t hi[4];
};

// The helpers of the inner loop are forced inline: called out of line (GCC 12 does so for
// two_groups), they get the accumulators through memory and the loop turns into loads and
// stores; inlined, the accumulators stay in registers.

// Input bytes 4g..4g+3 of a row, XORed with `flip`, in all four 32-bit lanes. memcpy: the row
// is bytes, and may be at any alignment.
[[gnu::always_inline]] inline int8x16_t replicate_group(const std::uint8_t* x_row, std::size_t g,
                                                        std::uint8_t flip) {
  std::uint32_t four = 0;
  std::memcpy(&four, x_row + g * 4, sizeof four);
  four ^= std::uint32_t{flip} * 0x01010101U;
  return vreinterpretq_s8_u32(vdupq_n_u32(four));
}

// Two groups at once. Each int16 lane holds two products; the fed inputs are in [-128, 127]
// (x - 128 for uint8 x, or int8 x in [-127, 127]) and |w| <= 127 (kMaxAbsWeight), so
// |x*w| <= 128 * 127 = 16256 and a sum of two is at most 32512 < 32767: exact in int16.
// SADALP then widens into int32, where the whole dot product fits (< 2^25 with the bias).
template <std::size_t kRows>
[[gnu::always_inline]] inline void two_groups(const std::int8_t* w, const int8x16_t (&xa)[kRows],
                                              const int8x16_t (&xb)[kRows], Partial (&acc)[kRows]) {
  for (std::size_t j = 0; j < 4; ++j) {
    const int8x16_t wa = vld1q_s8(w + j * 16);
    const int8x16_t wb = vld1q_s8(w + kBlockBytes + j * 16);
    for (std::size_t r = 0; r < kRows; ++r) {
      int16x8_t lo = vmull_s8(vget_low_s8(wa), vget_low_s8(xa[r]));
      lo = vmlal_s8(lo, vget_low_s8(wb), vget_low_s8(xb[r]));
      int16x8_t hi = vmull_high_s8(wa, xa[r]);
      hi = vmlal_high_s8(hi, wb, xb[r]);
      acc[r].lo[j] = vpadalq_s16(acc[r].lo[j], lo);
      acc[r].hi[j] = vpadalq_s16(acc[r].hi[j], hi);
    }
  }
}

// The last group when the count is odd: one product per int16 lane.
template <std::size_t kRows>
[[gnu::always_inline]] inline void one_group(const std::int8_t* w, const int8x16_t (&xa)[kRows],
                                             Partial (&acc)[kRows]) {
  for (std::size_t j = 0; j < 4; ++j) {
    const int8x16_t wa = vld1q_s8(w + j * 16);
    for (std::size_t r = 0; r < kRows; ++r) {
      acc[r].lo[j] = vpadalq_s16(acc[r].lo[j], vmull_s8(vget_low_s8(wa), vget_low_s8(xa[r])));
      acc[r].hi[j] = vpadalq_s16(acc[r].hi[j], vmull_high_s8(wa, xa[r]));
    }
  }
}

// The dot product for neon::Kernel (neon_common.h): out[r][j] = bias + W x for rows 4j..4j+3 of
// the row block, batch row r of the tile.
struct Dot {
  template <std::size_t kRows>
  static void dot_tile(const Tile& t, const std::int32_t* bias, int32x4_t (&out)[kRows][4]);
};

template <std::size_t kRows>
void Dot::dot_tile(const Tile& t, const std::int32_t* bias, int32x4_t (&out)[kRows][4]) {
  Partial acc[kRows];
  for (std::size_t r = 0; r < kRows; ++r) {
    for (std::size_t j = 0; j < 4; ++j) {
      acc[r].lo[j] = vdupq_n_s32(0);
      acc[r].hi[j] = vdupq_n_s32(0);
    }
  }
  const std::int8_t* w = t.weights;
  std::size_t g = 0;
  // Two groups per iteration, from one 8-byte input load per row (inside the round_up(inputs, 4)
  // bytes the contract lets a kernel read, because both groups exist). Two, not four: with four
  // groups per iteration GCC 12 kept three times as many of the 2-row tile's accumulators on the
  // stack (see README.md).
  const uint8x8_t flip = vdup_n_u8(t.flip);
  for (; g + 2 <= t.groups; g += 2) {
    int8x16_t xa[kRows];
    int8x16_t xb[kRows];
    for (std::size_t r = 0; r < kRows; ++r) {
      const int32x2_t two =
          vreinterpret_s32_u8(veor_u8(vld1_u8(t.x + r * t.x_stride + g * 4), flip));
      xa[r] = vreinterpretq_s8_s32(vdupq_lane_s32(two, 0));
      xb[r] = vreinterpretq_s8_s32(vdupq_lane_s32(two, 1));
    }
    two_groups<kRows>(w, xa, xb, acc);
    w += 2 * kBlockBytes;
  }
  if (g < t.groups) {
    int8x16_t xa[kRows];
    for (std::size_t r = 0; r < kRows; ++r) {
      xa[r] = replicate_group(t.x + r * t.x_stride, g, t.flip);
    }
    one_group<kRows>(w, xa, acc);
  }
  // ADDP joins each row's two int32 halves: lanes become rows 4j..4j+3.
  for (std::size_t r = 0; r < kRows; ++r) {
    for (std::size_t j = 0; j < 4; ++j) {
      out[r][j] = vaddq_s32(vpaddq_s32(acc[r].lo[j], acc[r].hi[j]), vld1q_s32(bias + j * 4));
    }
  }
}

using Neon = neon::Kernel<Dot, kTileRows>;

}  // namespace

const KernelOps kNeonKernel{KernelId::kNeon, neon::weight_bytes, neon::prepare,
                            tile_driver::hidden_layer<Neon>, tile_driver::output_layer<Neon>};

}  // namespace acas::mlp
