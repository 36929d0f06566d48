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
void prepare(const LayerView& src, std::int8_t* weights, std::int32_t* bias);

// y[0..15] = requantize_relu(acc[r], multiplier[r], shift[r]) for the 16 rows of one row block,
// lanes 0..3 of a0 being rows 0..3, a1 rows 4..7 and so on. Bit-exact with requantize.h.
void requantize_store16(int32x4_t a0, int32x4_t a1, int32x4_t a2, int32x4_t a3,
                        const std::int32_t* multiplier, const std::int32_t* shift, std::int8_t* y);

}  // namespace acas::mlp::neon
