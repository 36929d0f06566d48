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
// reference's accumulator bit for bit. Precision::kInt16 (SMLAL by element on int16, shared with
// neon_dot) is the second half of this file.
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

// ---- Precision::kInt16, shared with neon_dot (layout and argument: neon_common.h, README.md) ----

using config::kColBlock16;
using config::kRowBlock;
using packed::kBlockElements16;

// Batch rows that share each loaded weight register: 4 rows x 4 accumulators = 16 registers, plus
// 2 for one input's weights and 4 for the rows' inputs, within the 32 vector registers.
constexpr int kTileRows16 = 4;

// The inputs of one batch tile and the row block's weights (kInt16).
struct Tile16 {
  const std::int16_t* weights;  // block (rb, 0); the row block's groups follow contiguously
  std::size_t groups;           // ceil(inputs / 2), at most kMaxWidth / 2
  const std::int16_t* x;        // first input row of the tile
  std::size_t x_stride;         // elements
};

// The accumulators of a tile: acc[r][j] lanes are rows 4j..4j+3 of the row block, batch row r. A
// one-row tile (batch 1, or the last row of a batch) would have only four dependency chains, each
// fed twice per group; it sends its odd inputs to a second set, odd[j], added at the end.
template <std::size_t kRows>
inline constexpr bool kSplit16 = kRows == 1;

// One input, element kLane of xs[r] for each tile row, times its 16 weights w[0..15] (rows 0..15,
// two registers): SMLAL / SMLAL2 by element, int16 x int16 -> int32, four rows per instruction.
// Each product is below 2^30 in magnitude (|w|, |x| <= 32767), and each accumulator lane is the
// row's bias (or 0) plus a subset of the row's products, within row_accumulator_bound <= 2^31 - 1
// (model_view.h; the engine checked it): no lane ever wraps.
template <std::size_t kRows, int kLane>
[[gnu::always_inline]] inline void input_lane(const std::int16_t* w, const int16x8_t (&xs)[kRows],
                                              int32x4_t (&acc)[kRows][4], int32x4_t (&odd)[4]) {
  const int16x8_t w0 = vld1q_s16(w);
  const int16x8_t w1 = vld1q_s16(w + 8);
  for (std::size_t r = 0; r < kRows; ++r) {
    int32x4_t(&a)[4] = kSplit16<kRows> && (kLane % 2 == 1) ? odd : acc[r];
    a[0] = vmlal_laneq_s16(a[0], vget_low_s16(w0), xs[r], kLane);
    a[1] = vmlal_high_laneq_s16(a[1], w0, xs[r], kLane);
    a[2] = vmlal_laneq_s16(a[2], vget_low_s16(w1), xs[r], kLane);
    a[3] = vmlal_high_laneq_s16(a[3], w1, xs[r], kLane);
  }
}

// out[r][j] = bias + W x for rows 4j..4j+3 of the row block, batch row r of the tile. In the
// transposed blocks, input 2q + k of a run of groups g..g+3 has its 16 weights at element
// (2q + k) * 16 from block g, so lane L of an 8-input load meets the weights at w + 16 L.
template <std::size_t kRows>
void dot_tile16(const Tile16& t, const std::int32_t* bias, int32x4_t (&out)[kRows][4]) {
  int32x4_t acc[kRows][4];
  int32x4_t odd[4];  // used only when kSplit16
  for (std::size_t j = 0; j < 4; ++j) {
    const int32x4_t b = vld1q_s32(bias + j * 4);
    for (std::size_t r = 0; r < kRows; ++r) {
      acc[r][j] = b;
    }
    odd[j] = vdupq_n_s32(0);
  }
  const std::int16_t* w = t.weights;
  std::size_t g = 0;
  // Four groups (8 inputs) per 16-byte input load; the load stays inside the round_up(inputs, 2)
  // elements the contract lets a kernel read, because all four groups exist.
  for (; g + 4 <= t.groups; g += 4) {
    int16x8_t xs[kRows];
    for (std::size_t r = 0; r < kRows; ++r) {
      xs[r] = vld1q_s16(t.x + r * t.x_stride + g * kColBlock16);
    }
    input_lane<kRows, 0>(w + 0 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 1>(w + 1 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 2>(w + 2 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 3>(w + 3 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 4>(w + 4 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 5>(w + 5 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 6>(w + 6 * kRowBlock, xs, acc, odd);
    input_lane<kRows, 7>(w + 7 * kRowBlock, xs, acc, odd);
    w += 4 * kBlockElements16;
  }
  // At most three groups left: the group's two inputs (4 bytes, memcpy: any alignment) in lanes 0
  // and 1, the same in every 32-bit lane.
  for (; g < t.groups; ++g) {
    int16x8_t xs[kRows];
    for (std::size_t r = 0; r < kRows; ++r) {
      std::uint32_t two = 0;
      std::memcpy(&two, t.x + r * t.x_stride + g * kColBlock16, sizeof two);
      xs[r] = vreinterpretq_s16_u32(vdupq_n_u32(two));
    }
    input_lane<kRows, 0>(w, xs, acc, odd);
    input_lane<kRows, 1>(w + kRowBlock, xs, acc, odd);
    w += kBlockElements16;
  }
  for (std::size_t r = 0; r < kRows; ++r) {
    for (std::size_t j = 0; j < 4; ++j) {
      out[r][j] = kSplit16<kRows> ? vaddq_s32(acc[r][j], odd[j]) : acc[r][j];
    }
  }
}

// y[0..15] = requantize_relu16(acc[r], multiplier[r], shift[r]) for the 16 rows of one row block
// (lanes as in requantize_store16). requantize4's argument holds for any int32 accumulator
// (product < 2^62, and the reference's product + 2^(s-1) < 2^63), so it gives min(v, 2^31 - 1) of
// the reference's nonnegative rounded value v; SQXTN int32 -> int16 then gives min(v, 32767) =
// kMaxActivation16, the reference's saturation.
void requantize16_store16(int32x4_t a0, int32x4_t a1, int32x4_t a2, int32x4_t a3,
                          const std::int32_t* multiplier, const std::int32_t* shift,
                          std::int16_t* y) {
  const int32x4_t r0 = neon::requantize4(a0, multiplier + 0, shift + 0);
  const int32x4_t r1 = neon::requantize4(a1, multiplier + 4, shift + 4);
  const int32x4_t r2 = neon::requantize4(a2, multiplier + 8, shift + 8);
  const int32x4_t r3 = neon::requantize4(a3, multiplier + 12, shift + 12);
  vst1q_s16(y, vqmovn_high_s32(vqmovn_s32(r0), r1));
  vst1q_s16(y + 8, vqmovn_high_s32(vqmovn_s32(r2), r3));
}

// The kInt16 tiles for tile_driver.h: one row block x up to kTileRows16 batch rows.
struct Kernel16 {
  template <typename Out, int RB, int NB>
  static void tile(const PreparedLayer& layer, std::size_t rb, const std::int16_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride) {
    static_assert(RB == 1, "the Arm kernels' tiles are one row block high");
    const std::size_t n_groups = packed::groups16(layer.inputs);
    const std::size_t row = rb * kRowBlock;
    const Tile16 t{layer.weights16 + rb * n_groups * kBlockElements16, n_groups, x, x_stride};
    int32x4_t sums[NB][4];
    dot_tile16<NB>(t, layer.bias + row, sums);
    for (std::size_t r = 0; r < NB; ++r) {
      if constexpr (sizeof(Out) == 2) {
        requantize16_store16(sums[r][0], sums[r][1], sums[r][2], sums[r][3], layer.multiplier + row,
                             layer.shift + row, out + r * out_stride + row);
      } else {
        for (std::size_t j = 0; j < 4; ++j) {
          vst1q_s32(out + r * out_stride + row + j * 4, sums[r][j]);
        }
      }
    }
  }

  // Bounds: row_blocks <= kMaxWidth / 16, batch <= kMaxBatch (Engine::check_call).
  template <typename Out>
  static void run16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, Out* out, std::size_t out_stride) {
    tile_driver::sweep<Kernel16, Out, 1, kTileRows16>(layer, x, x_stride, batch, out, out_stride);
  }
};

}  // namespace

namespace neon {

std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs) {
  return packed::weight_bytes16(inputs, outputs);
}

// packed::pack_weights16 with each block transposed (neon_common.h): W[o][i] goes to element
// (i % 2) * 16 + o % 16 of block (o / 16, i / 2) instead of (o % 16) * 2 + i % 2.
void prepare16(const LayerView& src, std::int16_t* weights, std::int32_t* bias) {
  std::memset(weights, 0, weight_bytes16(src.inputs, src.outputs));
  const std::size_t n_groups = packed::groups16(src.inputs);
  for (std::size_t o = 0; o < src.outputs; ++o) {
    const std::size_t rb = o / kRowBlock;
    const std::size_t r = o % kRowBlock;
    for (std::size_t i = 0; i < src.inputs; ++i) {
      const std::size_t g = i / kColBlock16;
      weights[(rb * n_groups + g) * kBlockElements16 + (i % kColBlock16) * kRowBlock + r] =
          src.weights16[o * src.inputs + i];
    }
  }
  packed::copy_bias16(src, bias);
}

void hidden_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int16_t* y, std::size_t y_stride) {
  tile_driver::hidden_layer16<Kernel16>(layer, x, x_stride, batch, y, y_stride);
}

void output_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int32_t* acc, std::size_t acc_stride) {
  tile_driver::output_layer16<Kernel16>(layer, x, x_stride, batch, acc, acc_stride);
}

}  // namespace neon

const KernelOps kNeonKernel{KernelId::kNeon,
                            neon::weight_bytes,
                            neon::prepare,
                            tile_driver::hidden_layer<Neon>,
                            tile_driver::output_layer<Neon>,
                            neon::weight_bytes16,
                            neon::prepare16,
                            neon::hidden_layer16,
                            neon::output_layer16};

}  // namespace acas::mlp
