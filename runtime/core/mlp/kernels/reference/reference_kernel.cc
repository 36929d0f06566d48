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

// An input byte as the layer defines it: int8 for the first layer, uint8 after a ReLU.
std::int32_t input_value(const PreparedLayer& layer, std::uint8_t byte) {
  return layer.signed_inputs ? std::int32_t{static_cast<std::int8_t>(byte)} : std::int32_t{byte};
}

std::int32_t dot(const PreparedLayer& layer, const std::uint8_t* x, std::size_t o) {
  const std::int8_t* w = layer.weights + o * layer.inputs;
  std::int32_t acc = layer.bias[o];
  for (std::size_t i = 0; i < layer.inputs; ++i) {
    acc += std::int32_t{w[i]} * input_value(layer, x[i]);
  }
  return acc;
}

void hidden_layer(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, std::uint8_t* y, std::size_t y_stride) {
  const std::size_t rows = round_up(layer.outputs, kRowBlock);
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t o = 0; o < rows; ++o) {
      y[b * y_stride + o] = o < layer.outputs ? requantize_relu(dot(layer, x + b * x_stride, o),
                                                                layer.multiplier[o], layer.shift[o])
                                              : std::uint8_t{0};
    }
  }
}

void output_layer(const PreparedLayer& layer, const std::uint8_t* x, std::size_t x_stride,
                  std::size_t batch, std::int32_t* acc, std::size_t acc_stride) {
  const std::size_t rows = round_up(layer.outputs, kRowBlock);
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t o = 0; o < rows; ++o) {
      acc[b * acc_stride + o] = o < layer.outputs ? dot(layer, x + b * x_stride, o) : 0;
    }
  }
}

// Precision::kInt16: int16 weights and activations, row-major, summed in int64 so that the oracle
// does not itself rely on the row bound that lets the optimized kernels sum in int32 (the engine
// refuses a layer whose bound exceeds int32, so the narrowing below is exact).
std::size_t weight_bytes16(std::uint16_t inputs, std::uint16_t outputs) {
  return std::size_t{inputs} * outputs * sizeof(std::int16_t);
}

void prepare16(const LayerView& src, std::int16_t* weights, std::int32_t* bias) {
  std::memcpy(weights, src.weights16, weight_bytes16(src.inputs, src.outputs));
  packed::copy_bias16(src, bias);
}

std::int32_t dot16(const PreparedLayer& layer, const std::int16_t* x, std::size_t o) {
  const std::int16_t* w = layer.weights16 + o * layer.inputs;
  std::int64_t acc = layer.bias[o];
  for (std::size_t i = 0; i < layer.inputs; ++i) {
    acc += std::int64_t{w[i]} * x[i];
  }
  return static_cast<std::int32_t>(acc);
}

void hidden_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int16_t* y, std::size_t y_stride) {
  const std::size_t rows = round_up(layer.outputs, kRowBlock);
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t o = 0; o < rows; ++o) {
      y[b * y_stride + o] = o < layer.outputs
                                ? requantize_relu16(dot16(layer, x + b * x_stride, o),
                                                    layer.multiplier[o], layer.shift[o])
                                : std::int16_t{0};
    }
  }
}

void output_layer16(const PreparedLayer& layer, const std::int16_t* x, std::size_t x_stride,
                    std::size_t batch, std::int32_t* acc, std::size_t acc_stride) {
  const std::size_t rows = round_up(layer.outputs, kRowBlock);
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t o = 0; o < rows; ++o) {
      acc[b * acc_stride + o] = o < layer.outputs ? dot16(layer, x + b * x_stride, o) : 0;
    }
  }
}

}  // namespace

const KernelOps kReferenceKernel{KernelId::kReference, weight_bytes,   prepare,   hidden_layer,
                                 output_layer,         weight_bytes16, prepare16, hidden_layer16,
                                 output_layer16};

}  // namespace acas::mlp
