// The weight layout every optimized kernel reads: blocks of kRowBlock (16) output rows by
// kColBlock (4) consecutive inputs, 64 bytes each, row-block major:
//
//   block (rb, g) at byte (rb * groups + g) * 64, groups = ceil(inputs / 4)
//   byte r * 4 + k of a block = W[rb * 16 + r][g * 4 + k], zero past the matrix edge
//
// One block is exactly one AVX-512 register (16 int32 lanes of 4 int8 products for vpdpbusd),
// two AVX2 registers, or four NEON registers (4 lanes of 4 for sdot), so all of them stream the
// weights once, in order, with a broadcast of 4 input bytes per group.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::mlp::packed {

using config::kColBlock;
using config::kRowBlock;

inline constexpr std::size_t kBlockBytes = kRowBlock * kColBlock;

inline std::size_t groups(std::uint16_t inputs) {
  return config::round_up(inputs, kColBlock) / kColBlock;
}
inline std::size_t row_blocks(std::uint16_t outputs) {
  return config::round_up(outputs, kRowBlock) / kRowBlock;
}

inline std::size_t weight_bytes(std::uint16_t inputs, std::uint16_t outputs) {
  return row_blocks(outputs) * groups(inputs) * kBlockBytes;
}

// Row-major weights (outputs x inputs) into blocks of kRowBlock rows x kCols inputs, zero past
// the matrix edge: the one packing both precisions use.
template <std::size_t kCols, typename W>
void pack_blocks(const W* src, std::uint16_t inputs, std::uint16_t outputs, W* dst) {
  const std::size_t n_groups = config::round_up(inputs, kCols) / kCols;
  std::memset(dst, 0, row_blocks(outputs) * n_groups * kRowBlock * kCols * sizeof(W));
  for (std::size_t o = 0; o < outputs; ++o) {
    const std::size_t rb = o / kRowBlock;
    const std::size_t r = o % kRowBlock;
    for (std::size_t i = 0; i < inputs; ++i) {
      const std::size_t g = i / kCols;
      dst[(rb * n_groups + g) * kRowBlock * kCols + r * kCols + i % kCols] = src[o * inputs + i];
    }
  }
}

inline void pack_weights(const LayerView& src, std::int8_t* dst) {
  pack_blocks<kColBlock>(src.weights, src.inputs, src.outputs, dst);
}

// Biases padded with zeros to whole row blocks, plus input_offset * (sum of the row's weights).
// A kernel that feeds the multiplier x + d instead of x (to fit its instruction's operand
// signedness) passes input_offset = -d: sum (x + d) w - d sum w = sum x w, exact in int32.
inline void copy_bias(const LayerView& src, std::int32_t input_offset, std::int32_t* dst) {
  for (std::size_t o = 0; o < config::round_up(src.outputs, kRowBlock); ++o) {
    std::int32_t row_sum = 0;
    for (std::size_t i = 0; o < src.outputs && i < src.inputs; ++i) {
      row_sum += src.weights[o * src.inputs + i];
    }
    dst[o] = o < src.outputs ? src.bias[o] + input_offset * row_sum : 0;
  }
}

// Precision::kInt16: the same 64-byte blocks, of 16 rows x kColBlock16 (2) int16 inputs:
//
//   block (rb, g) at element (rb * groups16 + g) * 32, groups16 = ceil(inputs / 2)
//   element r * 2 + k of a block = W[rb * 16 + r][g * 2 + k], zero past the matrix edge
//
// One block is one AVX-512 register (16 int32 lanes of 2 int16 products for vpdpwssd), two AVX2
// registers (vpmaddwd) or four NEON registers.
using config::kColBlock16;
inline constexpr std::size_t kBlockElements16 = kRowBlock * kColBlock16;

inline std::size_t groups16(std::uint16_t inputs) {
  return config::round_up(inputs, kColBlock16) / kColBlock16;
}

inline std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs) {
  return row_blocks(outputs) * groups16(inputs) * kBlockElements16 * sizeof(std::int16_t);
}

inline void pack_weights16(const LayerView& src, std::int16_t* dst) {
  pack_blocks<kColBlock16>(src.weights16, src.inputs, src.outputs, dst);
}

// Biases padded with zeros to whole row blocks (kInt16 kernels need no input offset).
inline void copy_bias16(const LayerView& src, std::int32_t* dst) {
  for (std::size_t o = 0; o < config::round_up(src.outputs, kRowBlock); ++o) {
    dst[o] = o < src.outputs ? src.bias[o] : 0;
  }
}

}  // namespace acas::mlp::packed
