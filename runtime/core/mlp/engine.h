// The int8 MLP inference engine: owns no memory, runs any network within config/capacities.h on
// the kernel it was given, in an arena the caller provides.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/config/capacities.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::mlp {

enum class EngineStatus : std::uint8_t {
  kOk,
  kNotInitialized,
  kNoLayers,
  kTooManyLayers,
  kWidthOverCapacity,
  kLayerChainMismatch,  // a layer's inputs differ from the previous layer's outputs
  kMissingTensor,
  kWeightOutOfRange,
  kBiasOutOfRange,
  kRequantOutOfRange,
  kInputTransformInvalid,  // non-finite constant, lo > hi, range or scale not positive
  kArenaTooSmall,
  kBatchOverCapacity,
  kBadPrecision,              // not a Precision, or quantized inputs of the other precision
  kQuantizedInputOutOfRange,  // run_quantized given -128 (int8) or -32768 (int16)
  kAccumulatorBoundExceeded,  // kInt16: row_accumulator_bound over int32 (model_view.h)
};
const char* to_string(EngineStatus status);

// Checks everything Engine::init relies on, without touching memory other than the view's.
EngineStatus validate(const ModelView& model);

// Arena bytes Engine::init needs for this model (only meaningful when validate() passes).
std::size_t arena_bytes_needed(const ModelView& model, const KernelOps& kernel);

// Physical input -> int8, the engine's first step; exposed so tools and tests can show it.
std::int8_t quantize_input(float x, float lo, float hi, float mean, float range, float scale);
// The same for Precision::kInt16: saturated to [-32767, 32767].
std::int16_t quantize_input16(float x, float lo, float hi, float mean, float range, float scale);

// Index of the advisory: the best output under `rule`; ties go to the lowest index.
std::uint16_t select_output(std::span<const float> q, OutputRule rule);

class Engine {
 public:
  // Validates the model, copies its tensors into `arena` in the kernel's layout. The view may be
  // discarded afterwards. On failure the engine stays uninitialized.
  EngineStatus init(const ModelView& model, const KernelOps& kernel, std::span<std::byte> arena);

  // q = network(inputs) for `batch` rows of input_dim() floats; q holds batch x output_dim().
  EngineStatus infer(std::span<const float> inputs, std::size_t batch, std::span<float> q);

  // The exact integer outputs (last-layer accumulators), batch x output_dim(): what golden
  // vectors pin and what the kernel tests compare.
  EngineStatus infer_accumulators(std::span<const float> inputs, std::size_t batch,
                                  std::span<std::int32_t> acc);

  // Same, from already quantized inputs (batch x input_dim()): int8 for Precision::kInt8, int16
  // for kInt16 (kBadPrecision for the other).
  EngineStatus run_quantized(std::span<const std::int8_t> inputs, std::size_t batch,
                             std::span<std::int32_t> acc);
  EngineStatus run_quantized(std::span<const std::int16_t> inputs, std::size_t batch,
                             std::span<std::int32_t> acc);

  bool initialized() const { return kernel_ != nullptr; }
  std::uint16_t input_dim() const { return num_layers_ == 0 ? 0 : layers_[0].inputs; }
  std::uint16_t output_dim() const {
    return num_layers_ == 0 ? 0 : layers_[num_layers_ - 1].outputs;
  }
  OutputRule rule() const { return rule_; }
  Precision precision() const { return precision_; }
  const KernelOps* kernel() const { return kernel_; }

 private:
  struct InputParams {
    float lo, hi, mean, range;
  };

  EngineStatus check_call(std::size_t batch, std::size_t inputs_size, std::size_t inputs_needed,
                          std::size_t out_size) const;
  void quantize_rows(std::span<const float> inputs, std::size_t batch);
  void run_layers(std::size_t batch);
  std::int16_t* activations16(std::size_t buffer) const;
  template <typename T>
  EngineStatus run_quantized_as(Precision precision, std::span<const T> inputs, std::size_t batch,
                                std::span<std::int32_t> acc);
  void copy_accumulators(std::size_t batch, std::span<std::int32_t> acc) const;

  const KernelOps* kernel_ = nullptr;
  std::uint16_t num_layers_ = 0;
  OutputRule rule_ = OutputRule::kArgMax;
  Precision precision_ = Precision::kInt8;
  std::array<PreparedLayer, config::kMaxLayers> layers_{};
  const InputParams* input_params_ = nullptr;  // input_dim() entries in the arena
  float input_scale_ = 0.0F;
  const float* out_scale_ = nullptr;   // output_dim() entries in the arena
  const float* out_offset_ = nullptr;  // output_dim() entries in the arena
  std::array<std::uint8_t*, 2> activations_{};
  std::size_t activation_stride_ = 0;  // elements of the precision's activation type
  std::int32_t* accumulators_ = nullptr;
  std::size_t accumulator_stride_ = 0;
};

}  // namespace acas::mlp
