// What the two Arm kernels (neon/ and neon_dot/) share: the packed layout's prepare step and the
// vectorised requantization, the whole Precision::kInt16 path, and the tile wrapper around each
// kernel's dot product that plugs it into kernels/tile_driver.h. prepare, requantization and the
// kInt16 entry points are defined once, in neon_kernel.cc, which is compiled for the Armv8-A
// baseline. The dot-product kernel calls them instead of instantiating its own copies, because
// its translation unit is compiled with -march=armv8.2-a+dotprod: an inline function emitted
// there could be the copy the linker keeps for everyone, and then baseline code (the reference
// kernel's callers included) would run instructions the CPU may not have. For the same reason
// everything else here is either a constant, a plain struct, or a template in an unnamed
// namespace (internal linkage: each kernel's translation unit instantiates its own copy, for its
// own ISA, which no other object can pick).
#pragma once

#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/packed_layout.h"
#include "runtime/core/mlp/model_view.h"
// After kernel.h and packed_layout.h, which it uses; templates in an unnamed namespace only.
#include "runtime/core/mlp/kernels/tile_driver.h"

namespace acas::mlp::neon {

// The shared packed layout of kernels/packed_layout.h; the two Arm kernels use it unchanged.
std::size_t weight_bytes(std::uint16_t inputs, std::uint16_t outputs);

// Both Arm kernels multiply signed x signed (SMULL/SMLAL, SDOT), so they feed uint8 inputs
// (signed_inputs false: ReLU outputs in [0, 255]) as x ^ 0x80 = x - 128, an int8 in [-128, 127],
// and prepare folds the difference into the bias: bias + 128 * rowsum(W). int8 inputs (the first
// layer) are fed unchanged, with the bias unchanged.
inline constexpr std::int32_t kUnsignedInputOffset = 128;
void prepare(const LayerView& src, bool signed_inputs, std::int8_t* weights, std::int32_t* bias);

// The byte XORed into every uint8 input byte before the signed multiply (x ^ 0x80 read as int8 is
// x - 128); int8 inputs get 0, i.e. are fed unchanged. The padding bytes past `inputs` (zero)
// become -128 for uint8 inputs, but their packed weights are zero, so they still add nothing.
// (A constant, not an inline function: nothing from this header may be emitted in the +dotprod
// translation unit.)
inline constexpr std::uint8_t kUnsignedInputFlip = 0x80;

// y[0..15] = requantize_relu(acc[r], multiplier[r], shift[r]) for the 16 rows of one row block,
// lanes 0..3 of a0 being rows 0..3, a1 rows 4..7 and so on; uint8 in [0, 255]. Bit-exact with
// requantize.h.
void requantize_store16(int32x4_t a0, int32x4_t a1, int32x4_t a2, int32x4_t a3,
                        const std::int32_t* multiplier, const std::int32_t* shift, std::uint8_t* y);

// Precision::kInt16 (kernel.h), the same for both Arm kernels: SDOT is 8-bit only, so the
// dot-product extension has nothing to add to 16-bit arithmetic, and these four are defined once,
// in neon_kernel.cc, for the baseline ISA (no +dotprod code can reach callers through them); the
// dot-product kernel's KernelOps point at them.
//
// Layout: the packed layout's 64-byte blocks of 16 rows x 2 inputs (packed_layout.h: same blocks,
// same order, same weight_bytes16), transposed inside each block so that one register holds one
// input's weights for 8 rows:
//
//   element k * 16 + r of block (rb, g) = W[rb * 16 + r][g * 2 + k], zero past the matrix edge
//
// Sums: SMLAL/SMLAL2 by element (int16 x int16 -> int32), started at the plain bias; exact in any
// order because the engine checked row_accumulator_bound (model_view.h). Hidden layers requantize
// like requantize_relu16 (requantize.h) and store int16 in [0, 32767].
std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs);
void prepare16(const LayerView& src, std::int16_t* weights, std::int32_t* bias);
void hidden_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int16_t* y, std::size_t y_stride);
void output_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int32_t* acc, std::size_t acc_stride);

// The inputs of one batch tile and the row block's weights.
struct Tile {
  const std::int8_t* weights;  // block (rb, 0); the row block's groups follow contiguously
  std::size_t groups;          // ceil(inputs / 4), at most kMaxWidth / 4
  const std::uint8_t* x;       // first input row of the tile
  std::size_t x_stride;
  std::uint8_t flip;  // XORed into every input byte: kUnsignedInputFlip or 0
};

namespace {  // NOLINT(cert-dcl59-cpp): per-TU instantiation is the point (see above)

// An Arm kernel for tile_driver.h: tiles of one row block x kTileRows batch rows, on the kernel's
//
//   template <std::size_t kRows>
//   static void Dot::dot_tile(const Tile& t, const std::int32_t* bias, int32x4_t (&out)[kRows][4]);
//
// which sets out[r][j] = bias + W x for rows 4j..4j+3 of the row block, batch row r of the tile.
// Hidden layers requantize the sums to uint8, the output layer stores them as they are. Row block
// outer, batch tiles inner: one row block's weights (at most 8 KiB) stay in L1 while every batch
// row passes over them; groups <= kMaxWidth / 4 (the engine validated the widths).
template <class Dot, int kTileRows>
struct Kernel {
  template <typename Out, int RB, int NB>
  static void tile(const PreparedLayer& layer, std::size_t rb, const std::uint8_t* x,
                   std::size_t x_stride, Out* out, std::size_t out_stride) {
    static_assert(RB == 1, "the Arm kernels' tiles are one row block high");
    const std::size_t n_groups = packed::groups(layer.inputs);
    const std::size_t row = rb * config::kRowBlock;
    const Tile t{layer.weights + rb * n_groups * packed::kBlockBytes, n_groups, x, x_stride,
                 layer.signed_inputs ? std::uint8_t{0} : kUnsignedInputFlip};
    int32x4_t sums[NB][4];
    Dot::template dot_tile<NB>(t, layer.bias + row, sums);
    for (std::size_t r = 0; r < NB; ++r) {
      if constexpr (sizeof(Out) == 1) {
        requantize_store16(sums[r][0], sums[r][1], sums[r][2], sums[r][3], layer.multiplier + row,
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
  static void run(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, Out* out, std::size_t out_stride) {
    tile_driver::sweep<Kernel, Out, 1, kTileRows>(layer, x, x_stride, batch, out, out_stride);
  }
};

}  // namespace

}  // namespace acas::mlp::neon
