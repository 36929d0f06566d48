// What the two Arm kernels (neon/ and neon_dot/) share: the packed layout's prepare step and the
// vectorised requantization. Both are defined once, in neon_kernel.cc, which is compiled for the
// Armv8-A baseline. The dot-product kernel calls them instead of instantiating its own copies,
// because its translation unit is compiled with -march=armv8.2-a+dotprod: an inline function
// emitted there could be the copy the linker keeps for everyone, and then baseline code (the
// reference kernel's callers included) would run instructions the CPU may not have.
#pragma once

#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

#include "runtime/core/mlp/model_view.h"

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

}  // namespace acas::mlp::neon
