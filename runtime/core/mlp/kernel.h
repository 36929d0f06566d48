// The interface every int8 kernel implements (TensorFlow Lite Micro's split: one reference kernel
// that is the oracle, optimized siblings that must match it bit for bit).
//
// Data layout contract, shared by the engine and all kernels:
// - Activations are byte rows, one per batch element, `stride` bytes apart. The first layer's
//   inputs are int8 in [-127, 127] (never -128; PreparedLayer::signed_inputs is true); every
//   later layer's inputs are the previous layer's ReLU outputs, uint8 in [0, 255]. A kernel reads
//   round_up(inputs, kColBlock) bytes of each input row; the bytes past `inputs` are zero.
// - A hidden layer writes round_up(outputs, kRowBlock) uint8 of each output row; the padding
//   outputs (whose weights, bias and multiplier are zero) come out as 0.
// - The output layer writes round_up(outputs, kRowBlock) int32 accumulators per row.
// - Per-row parameters (bias, multiplier, shift) are padded to round_up(outputs, kRowBlock) with
//   bias 0, multiplier 0, shift kMinShift.
// - Weights are in the kernel's own layout, written by its `prepare` from the row-major view.
// - Precision::kInt16 (model_view.h) has entry points of its own (the `*16` members): activations
//   are int16 rows, `stride` elements apart; the first layer's inputs are in [-32767, 32767],
//   every later layer's in [0, 32767]; a kernel reads round_up(inputs, kColBlock16) elements of
//   each row, the ones past `inputs` zero; a hidden layer writes round_up(outputs, kRowBlock)
//   int16 per row, padding outputs 0. The engine has checked row_accumulator_bound, so a kernel may
//   sum the products in any order in int32.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/core/mlp/model_view.h"

namespace acas::mlp {

enum class KernelId : std::uint8_t { kReference, kAvx2, kAvx512Vnni, kNeon, kNeonDot };
inline constexpr std::size_t kKernelCount = 5;

// Printable names, also what --kernel and ACAS_KERNEL accept.
const char* to_string(KernelId id);

struct PreparedLayer {
  std::uint16_t inputs = 0;
  std::uint16_t outputs = 0;
  const std::int8_t* weights = nullptr;     // kernel layout, weight_bytes(inputs, outputs) long
  const std::int16_t* weights16 = nullptr;  // kInt16: kernel layout, weight_bytes16 long
  const std::int32_t* bias = nullptr;       // kernel-adjusted, round_up(outputs, kRowBlock)
  const std::int32_t* multiplier = nullptr;
  const std::int32_t* shift = nullptr;
  bool signed_inputs = true;  // true: int8 inputs in [-127, 127]; false: uint8 in [0, 255]
};

struct KernelOps {
  KernelId id;
  // Bytes of packed weights for one layer.
  std::size_t (*weight_bytes)(std::uint16_t inputs, std::uint16_t outputs);
  // Writes the layer's weights in this kernel's layout and its biases, into which a kernel may
  // fold a correction for the way it reads inputs of this signedness. `bias` has
  // round_up(outputs, kRowBlock) entries; padding entries must be written as well.
  void (*prepare)(const LayerView& src, bool signed_inputs, std::int8_t* weights,
                  std::int32_t* bias);
  // y = relu(requantize(W x + b)) for `batch` rows.
  void (*hidden_layer)(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                       std::size_t batch, std::uint8_t* y, std::size_t y_stride);
  // acc = W x + b for `batch` rows.
  void (*output_layer)(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                       std::size_t batch, std::int32_t* acc, std::size_t acc_stride);

  // Precision::kInt16: the same four operations on int16 weights and activations (strides in
  // elements). `prepare16` writes the weights and the plain padded biases.
  std::size_t (*weight_bytes16)(std::uint16_t inputs, std::uint16_t outputs);
  void (*prepare16)(const LayerView& src, std::int16_t* weights, std::int32_t* bias);
  void (*hidden_layer16)(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                         std::size_t batch, std::int16_t* y, std::size_t y_stride);
  void (*output_layer16)(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                         std::size_t batch, std::int32_t* acc, std::size_t acc_stride);
};

// The kernels this build contains; each is defined in its own folder under kernels/. A kernel of
// another architecture is simply absent (kernel_ops returns nullptr for it).
const KernelOps* kernel_ops(KernelId id);

}  // namespace acas::mlp
