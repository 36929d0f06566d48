// The oracle: plain loops over row-major weights, slow by design and obviously right. Every
// optimized kernel is tested bit for bit against this one.
#include <cstring>

#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/kernels/kernel_registry.h"
#include "runtime/core/mlp/kernels/packed_layout.h"
#include "runtime/core/mlp/requantize.h"

namespace acas::mlp {
namespace {

using config::kRowBlock;
using config::round_up;

std::size_t weight_bytes(std::uint16_t inputs, std::uint16_t outputs) {
  return std::size_t{inputs} * outputs;
}

void prepare(const LayerView& src, bool /*signed_inputs*/, std::int8_t* weights,
             std::int32_t* bias) {
  std::memcpy(weights, src.weights, weight_bytes(src.inputs, src.outputs));
  packed::copy_bias(src, 0, bias);
}

// Precision::kInt16: int16 weights and activations, row-major.
std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs) {
  return std::size_t{inputs} * outputs * sizeof(std::int16_t);
}

void prepare16(const LayerView& src, std::int16_t* weights, std::int32_t* bias) {
  std::memcpy(weights, src.weights16, weight_bytes16(src.inputs, src.outputs));
  packed::copy_bias16(src, bias);
}

// One layer's arithmetic for either precision, told apart by the activation type: uint8 bytes
// (int8 for the first layer, uint8 after a ReLU) or int16 values.
std::int64_t input_value(const PreparedLayer& layer, std::uint8_t byte) {
  return layer.signed_inputs ? std::int64_t{static_cast<std::int8_t>(byte)} : std::int64_t{byte};
}
std::int64_t input_value(const PreparedLayer& /*layer*/, std::int16_t value) {
  return value;
}
std::int64_t weight(const PreparedLayer& layer, std::size_t k, const std::uint8_t* /*type*/) {
  return layer.weights[k];
}
std::int64_t weight(const PreparedLayer& layer, std::size_t k, const std::int16_t* /*type*/) {
  return layer.weights16[k];
}
std::uint8_t requantize(std::int32_t acc, const PreparedLayer& layer, std::size_t o,
                        const std::uint8_t* /*type*/) {
  return requantize_relu(acc, layer.multiplier[o], layer.shift[o]);
}
std::int16_t requantize(std::int32_t acc, const PreparedLayer& layer, std::size_t o,
                        const std::int16_t* /*type*/) {
  return requantize_relu16(acc, layer.multiplier[o], layer.shift[o]);
}

// Summed in int64, so that the oracle does not itself rely on the bounds that let the optimized
// kernels sum in int32 (the engine refuses a layer that breaks them, so the narrowing is exact).
template <typename In>
std::int32_t dot(const PreparedLayer& layer, const In* x, std::size_t o) {
  std::int64_t acc = layer.bias[o];
  for (std::size_t i = 0; i < layer.inputs; ++i) {
    acc += weight(layer, o * layer.inputs + i, x) * input_value(layer, x[i]);
  }
  return static_cast<std::int32_t>(acc);
}

template <typename In>
void hidden_layer(const PreparedLayer& layer, const In* x, std::size_t x_stride, std::size_t batch,
                  In* y, std::size_t y_stride) {
  const std::size_t rows = round_up(layer.outputs, kRowBlock);
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t o = 0; o < rows; ++o) {
      y[b * y_stride + o] =
          o < layer.outputs ? requantize(dot(layer, x + b * x_stride, o), layer, o, x) : In{0};
    }
  }
}

template <typename In>
void output_layer(const PreparedLayer& layer, const In* x, std::size_t x_stride, std::size_t batch,
                  std::int32_t* acc, std::size_t acc_stride) {
  const std::size_t rows = round_up(layer.outputs, kRowBlock);
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t o = 0; o < rows; ++o) {
      acc[b * acc_stride + o] = o < layer.outputs ? dot(layer, x + b * x_stride, o) : 0;
    }
  }
}

}  // namespace

const KernelOps kReferenceKernel{
    KernelId::kReference,       weight_bytes,   prepare,   hidden_layer<std::uint8_t>,
    output_layer<std::uint8_t>, weight_bytes16, prepare16, hidden_layer<std::int16_t>,
    output_layer<std::int16_t>};

}  // namespace acas::mlp
