#include "runtime/core/mlp/engine.h"

#include <cmath>
#include <cstring>

#include "runtime/core/mlp/requantize.h"

namespace acas::mlp {
namespace {

using config::kAlignment;
using config::kMaxBatch;
using config::kMaxLayers;
using config::kMaxWidth;
using config::kRowBlock;
using config::round_up;

// Carves aligned pieces off the caller's arena; it never frees, like TFLite Micro's allocator.
class ArenaCarver {
 public:
  explicit ArenaCarver(std::span<std::byte> arena) : arena_(arena) {}
  // Measures only: take() returns nullptr and counts as if the arena started aligned.
  ArenaCarver() : measuring_(true) {}

  std::byte* take(std::size_t bytes) {
    if (measuring_) {
      used_ = round_up(used_, kAlignment) + bytes;
      return nullptr;
    }
    const auto base = reinterpret_cast<std::uintptr_t>(arena_.data());
    const std::size_t start = round_up(base + used_, kAlignment) - base;
    if (start > arena_.size() || arena_.size() - start < bytes) {
      overflow_ = true;
      return nullptr;
    }
    used_ = start + bytes;
    return arena_.data() + start;
  }
  template <typename T>
  T* take_array(std::size_t count) {
    return reinterpret_cast<T*>(take(count * sizeof(T)));
  }
  bool overflowed() const { return overflow_; }
  std::size_t used() const { return used_; }

 private:
  std::span<std::byte> arena_;
  bool measuring_ = false;
  std::size_t used_ = 0;
  bool overflow_ = false;
};

bool finite_all(const float* values, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) {
      return false;
    }
  }
  return true;
}

std::size_t max_width(const ModelView& model) {
  std::size_t width = model.layers[0].inputs;
  for (std::size_t l = 0; l < model.num_layers; ++l) {
    width = width > model.layers[l].outputs ? width : model.layers[l].outputs;
  }
  return width;
}

EngineStatus validate_weights(const LayerView& layer, Precision precision, bool signed_inputs) {
  const std::size_t weight_count = std::size_t{layer.inputs} * layer.outputs;
  if (precision == Precision::kInt8) {
    if (layer.weights == nullptr) {
      return EngineStatus::kMissingTensor;
    }
    for (std::size_t i = 0; i < weight_count; ++i) {
      if (layer.weights[i] < -kMaxAbsWeight) {
        return EngineStatus::kWeightOutOfRange;
      }
    }
    return EngineStatus::kOk;
  }
  if (layer.weights16 == nullptr) {
    return EngineStatus::kMissingTensor;
  }
  for (std::size_t i = 0; i < weight_count; ++i) {
    if (layer.weights16[i] < -kMaxAbsWeight16) {
      return EngineStatus::kWeightOutOfRange;
    }
  }
  for (std::size_t o = 0; o < layer.outputs; ++o) {
    if (row_accumulator_bound(layer, o, signed_inputs) > kMaxAccumulator) {
      return EngineStatus::kAccumulatorBoundExceeded;
    }
  }
  return EngineStatus::kOk;
}

EngineStatus validate_layer(const LayerView& layer, Precision precision, bool is_output,
                            bool signed_inputs) {
  if (layer.inputs == 0 || layer.outputs == 0 || layer.inputs > kMaxWidth ||
      layer.outputs > kMaxWidth) {
    return EngineStatus::kWidthOverCapacity;
  }
  const bool params_present = is_output
                                  ? (layer.out_scale != nullptr && layer.out_offset != nullptr)
                                  : (layer.multiplier != nullptr && layer.shift != nullptr);
  if (layer.bias == nullptr || !params_present) {
    return EngineStatus::kMissingTensor;
  }
  for (std::size_t o = 0; o < layer.outputs; ++o) {
    if (layer.bias[o] < -max_abs_bias(precision) || layer.bias[o] > max_abs_bias(precision)) {
      return EngineStatus::kBiasOutOfRange;
    }
    if (!is_output &&
        (layer.multiplier[o] < 0 || layer.shift[o] < kMinShift || layer.shift[o] > kMaxShift)) {
      return EngineStatus::kRequantOutOfRange;
    }
  }
  if (is_output && (!finite_all(layer.out_scale, layer.outputs) ||
                    !finite_all(layer.out_offset, layer.outputs))) {
    return EngineStatus::kRequantOutOfRange;
  }
  return validate_weights(layer, precision, signed_inputs);
}

EngineStatus validate_input(const InputView& input, std::size_t dim) {
  if (input.lo == nullptr || input.hi == nullptr || input.mean == nullptr ||
      input.range == nullptr) {
    return EngineStatus::kMissingTensor;
  }
  if (!std::isfinite(input.scale) || !(input.scale > 0.0F) || !finite_all(input.lo, dim) ||
      !finite_all(input.hi, dim) || !finite_all(input.mean, dim) || !finite_all(input.range, dim)) {
    return EngineStatus::kInputTransformInvalid;
  }
  for (std::size_t i = 0; i < dim; ++i) {
    if (input.lo[i] > input.hi[i] || !(input.range[i] > 0.0F)) {
      return EngineStatus::kInputTransformInvalid;
    }
  }
  return EngineStatus::kOk;
}

// The arena plan, computed once so that arena_bytes_needed and init can never disagree.
struct Plan {
  std::size_t activation_stride;  // elements
  std::size_t activation_bytes;   // one buffer: kMaxBatch rows
  std::size_t accumulator_stride;
};

std::size_t element_bytes(Precision precision) {
  return precision == Precision::kInt16 ? sizeof(std::int16_t) : sizeof(std::uint8_t);
}

Plan make_plan(const ModelView& model) {
  const std::size_t elements = element_bytes(model.precision);
  const std::size_t stride = round_up(max_width(model) * elements, kAlignment) / elements;
  return Plan{stride, kMaxBatch * stride * elements,
              round_up(model.layers[model.num_layers - 1].outputs, kRowBlock)};
}

std::size_t weight_bytes(const KernelOps& kernel, Precision precision, const LayerView& layer) {
  return precision == Precision::kInt16 ? kernel.weight_bytes16(layer.inputs, layer.outputs)
                                        : kernel.weight_bytes(layer.inputs, layer.outputs);
}

}  // namespace

const char* to_string(EngineStatus status) {
  switch (status) {
    case EngineStatus::kOk:
      return "ok";
    case EngineStatus::kNotInitialized:
      return "engine not initialized";
    case EngineStatus::kNoLayers:
      return "model has no layers";
    case EngineStatus::kTooManyLayers:
      return "more layers than kMaxLayers";
    case EngineStatus::kWidthOverCapacity:
      return "layer width zero or over kMaxWidth";
    case EngineStatus::kLayerChainMismatch:
      return "layer inputs differ from previous outputs";
    case EngineStatus::kMissingTensor:
      return "missing tensor";
    case EngineStatus::kWeightOutOfRange:
      return "weight outside [-127, 127]";
    case EngineStatus::kBiasOutOfRange:
      return "bias outside [-2^24, 2^24] (int16: [-2^30, 2^30])";
    case EngineStatus::kRequantOutOfRange:
      return "requantization parameter out of range";
    case EngineStatus::kInputTransformInvalid:
      return "input normalisation invalid";
    case EngineStatus::kArenaTooSmall:
      return "arena too small";
    case EngineStatus::kBatchOverCapacity:
      return "batch over kMaxBatch or buffer too small";
    case EngineStatus::kQuantizedInputOutOfRange:
      return "quantized input is the most negative value of its type";
    case EngineStatus::kBadPrecision:
      return "unknown precision";
    case EngineStatus::kAccumulatorBoundExceeded:
      return "int16 row could overflow its int32 accumulator";
  }
  return "unknown engine status";
}

EngineStatus validate(const ModelView& model) {
  if (model.num_layers == 0) {
    return EngineStatus::kNoLayers;
  }
  if (model.num_layers > kMaxLayers) {
    return EngineStatus::kTooManyLayers;
  }
  if (model.precision != Precision::kInt8 && model.precision != Precision::kInt16) {
    return EngineStatus::kBadPrecision;
  }
  for (std::size_t l = 0; l < model.num_layers; ++l) {
    const LayerView& layer = model.layers[l];
    if (l > 0 && layer.inputs != model.layers[l - 1].outputs) {
      return EngineStatus::kLayerChainMismatch;
    }
    const EngineStatus status =
        validate_layer(layer, model.precision, l + 1 == model.num_layers, l == 0);
    if (status != EngineStatus::kOk) {
      return status;
    }
  }
  return validate_input(model.input, model.layers[0].inputs);
}

namespace {

// Lays the engine's storage out in the arena, handing each piece to `visit`.
template <typename Visit>
bool carve(const ModelView& model, const KernelOps& kernel, ArenaCarver& carver, Visit&& visit) {
  const Plan plan = make_plan(model);
  const std::uint16_t in_dim = model.layers[0].inputs;
  const std::uint16_t out_dim = model.layers[model.num_layers - 1].outputs;
  visit.input(carver.take(sizeof(float) * 4 * in_dim));
  visit.output(carver.take_array<float>(out_dim), carver.take_array<float>(out_dim));
  for (std::size_t l = 0; l < model.num_layers; ++l) {
    const LayerView& src = model.layers[l];
    const std::size_t rows = round_up(src.outputs, kRowBlock);
    visit.layer(l, carver.take(weight_bytes(kernel, model.precision, src)),
                carver.take_array<std::int32_t>(rows), carver.take_array<std::int32_t>(rows),
                carver.take_array<std::int32_t>(rows));
  }
  visit.buffers(plan, carver.take_array<std::uint8_t>(plan.activation_bytes),
                carver.take_array<std::uint8_t>(plan.activation_bytes),
                carver.take_array<std::int32_t>(kMaxBatch * plan.accumulator_stride));
  return !carver.overflowed();
}

struct MeasureOnly {
  void input(std::byte*) {}
  void output(float*, float*) {}
  void layer(std::size_t, std::byte*, std::int32_t*, std::int32_t*, std::int32_t*) {}
  void buffers(const Plan&, std::uint8_t*, std::uint8_t*, std::int32_t*) {}
};

}  // namespace

std::size_t arena_bytes_needed(const ModelView& model, const KernelOps& kernel) {
  ArenaCarver carver;
  MeasureOnly measure;
  carve(model, kernel, carver, measure);
  return carver.used() + kAlignment;  // slack for an arena that does not start aligned
}

namespace {

float quantize_input_to(float x, float lo, float hi, float mean, float range, float scale,
                        float limit) {
  if (std::isnan(x)) {
    return 0.0F;  // no information: the normalised mean
  }
  const float clamped = x < lo ? lo : (x > hi ? hi : x);
  float v = (clamped - mean) / range / scale;
  v = v > limit ? limit : (v < -limit ? -limit : v);
  return std::round(v);  // std::round: half away from zero, exact
}

}  // namespace

std::int8_t quantize_input(float x, float lo, float hi, float mean, float range, float scale) {
  return static_cast<std::int8_t>(quantize_input_to(x, lo, hi, mean, range, scale, 127.0F));
}

std::int16_t quantize_input16(float x, float lo, float hi, float mean, float range, float scale) {
  return static_cast<std::int16_t>(
      quantize_input_to(x, lo, hi, mean, range, scale, static_cast<float>(kMaxAbsWeight16)));
}

std::uint16_t select_output(std::span<const float> q, OutputRule rule) {
  std::uint16_t best = 0;
  for (std::size_t i = 1; i < q.size(); ++i) {
    const bool better = rule == OutputRule::kArgMax ? q[i] > q[best] : q[i] < q[best];
    if (better) {
      best = static_cast<std::uint16_t>(i);
    }
  }
  return best;
}

EngineStatus Engine::init(const ModelView& model, const KernelOps& kernel,
                          std::span<std::byte> arena) {
  kernel_ = nullptr;
  const EngineStatus status = validate(model);
  if (status != EngineStatus::kOk) {
    return status;
  }
  struct Fill {
    Engine& engine;
    const ModelView& model;
    const KernelOps& kernel;
    bool ok = true;
    void input(std::byte* dst) {
      ok = ok && dst != nullptr;
      if (!ok) {
        return;
      }
      auto* params = reinterpret_cast<InputParams*>(dst);
      for (std::size_t i = 0; i < model.layers[0].inputs; ++i) {
        params[i] = InputParams{model.input.lo[i], model.input.hi[i], model.input.mean[i],
                                model.input.range[i]};
      }
      engine.input_params_ = params;
      engine.input_scale_ = model.input.scale;
    }
    void output(float* scale, float* offset) {
      ok = ok && scale != nullptr && offset != nullptr;
      if (!ok) {
        return;
      }
      const LayerView& last = model.layers[model.num_layers - 1];
      std::memcpy(scale, last.out_scale, last.outputs * sizeof(float));
      std::memcpy(offset, last.out_offset, last.outputs * sizeof(float));
      engine.out_scale_ = scale;
      engine.out_offset_ = offset;
    }
    void layer(std::size_t l, std::byte* weights, std::int32_t* bias, std::int32_t* multiplier,
               std::int32_t* shift) {
      ok = ok && weights != nullptr && bias != nullptr && multiplier != nullptr && shift != nullptr;
      if (!ok) {
        return;
      }
      const LayerView& src = model.layers[l];
      const bool hidden = l + 1 < model.num_layers;
      for (std::size_t o = 0; o < round_up(src.outputs, kRowBlock); ++o) {
        const bool real = hidden && o < src.outputs;
        multiplier[o] = real ? src.multiplier[o] : 0;
        shift[o] = real ? src.shift[o] : kMinShift;
      }
      const bool signed_inputs = l == 0;  // later inputs are ReLU outputs
      PreparedLayer& prepared = engine.layers_[l];
      prepared = PreparedLayer{};
      if (model.precision == Precision::kInt16) {
        auto* w16 = reinterpret_cast<std::int16_t*>(weights);
        kernel.prepare16(src, w16, bias);
        prepared.weights16 = w16;
      } else {
        auto* w8 = reinterpret_cast<std::int8_t*>(weights);
        kernel.prepare(src, signed_inputs, w8, bias);
        prepared.weights = w8;
      }
      prepared.inputs = src.inputs;
      prepared.outputs = src.outputs;
      prepared.bias = bias;
      prepared.multiplier = multiplier;
      prepared.shift = shift;
      prepared.signed_inputs = signed_inputs;
    }
    void buffers(const Plan& plan, std::uint8_t* a, std::uint8_t* b, std::int32_t* acc) {
      ok = ok && a != nullptr && b != nullptr && acc != nullptr;
      if (!ok) {
        return;
      }
      // Zero padding between rows is part of the kernel contract (kernel.h).
      std::memset(a, 0, plan.activation_bytes);
      std::memset(b, 0, plan.activation_bytes);
      engine.activations_ = {a, b};
      engine.activation_stride_ = plan.activation_stride;
      engine.accumulators_ = acc;
      engine.accumulator_stride_ = plan.accumulator_stride;
    }
  };
  ArenaCarver carver(arena);
  Fill fill{*this, model, kernel};
  if (!carve(model, kernel, carver, fill) || !fill.ok) {
    return EngineStatus::kArenaTooSmall;
  }
  num_layers_ = model.num_layers;
  rule_ = model.rule;
  precision_ = model.precision;
  kernel_ = &kernel;
  return EngineStatus::kOk;
}

EngineStatus Engine::check_call(std::size_t batch, std::size_t inputs_size,
                                std::size_t inputs_needed, std::size_t out_size) const {
  if (kernel_ == nullptr) {
    return EngineStatus::kNotInitialized;
  }
  if (batch > kMaxBatch || inputs_size < inputs_needed || out_size < batch * output_dim()) {
    return EngineStatus::kBatchOverCapacity;
  }
  return EngineStatus::kOk;
}

void Engine::quantize_rows(std::span<const float> inputs, std::size_t batch) {
  const std::size_t dim = input_dim();
  for (std::size_t b = 0; b < batch; ++b) {
    for (std::size_t i = 0; i < dim; ++i) {
      const InputParams& p = input_params_[i];
      const float x = inputs[b * dim + i];
      if (precision_ == Precision::kInt16) {
        activations16(0)[b * activation_stride_ + i] =
            quantize_input16(x, p.lo, p.hi, p.mean, p.range, input_scale_);
      } else {
        // The first layer reads its bytes as int8 (kernel.h).
        activations_[0][b * activation_stride_ + i] =
            static_cast<std::uint8_t>(quantize_input(x, p.lo, p.hi, p.mean, p.range, input_scale_));
      }
    }
  }
}

std::int16_t* Engine::activations16(std::size_t buffer) const {
  return reinterpret_cast<std::int16_t*>(activations_[buffer]);
}

void Engine::run_layers(std::size_t batch) {
  std::size_t current = 0;
  const std::size_t stride = activation_stride_;
  for (std::size_t l = 0; l + 1 < num_layers_; ++l) {
    if (precision_ == Precision::kInt16) {
      kernel_->hidden_layer16(layers_[l], activations16(current), stride, batch,
                              activations16(1 - current), stride);
    } else {
      kernel_->hidden_layer(layers_[l], activations_[current], stride, batch,
                            activations_[1 - current], stride);
    }
    current = 1 - current;
  }
  const PreparedLayer& last = layers_[num_layers_ - 1];
  if (precision_ == Precision::kInt16) {
    kernel_->output_layer16(last, activations16(current), stride, batch, accumulators_,
                            accumulator_stride_);
  } else {
    kernel_->output_layer(last, activations_[current], stride, batch, accumulators_,
                          accumulator_stride_);
  }
}

void Engine::copy_accumulators(std::size_t batch, std::span<std::int32_t> acc) const {
  const std::size_t out = output_dim();
  for (std::size_t b = 0; b < batch; ++b) {
    std::memcpy(&acc[b * out], accumulators_ + b * accumulator_stride_, out * sizeof(std::int32_t));
  }
}

EngineStatus Engine::infer_accumulators(std::span<const float> inputs, std::size_t batch,
                                        std::span<std::int32_t> acc) {
  const EngineStatus status = check_call(batch, inputs.size(), batch * input_dim(), acc.size());
  if (status != EngineStatus::kOk) {
    return status;
  }
  quantize_rows(inputs, batch);
  run_layers(batch);
  copy_accumulators(batch, acc);
  return EngineStatus::kOk;
}

template <typename T>
EngineStatus Engine::run_quantized_as(Precision precision, std::span<const T> inputs,
                                      std::size_t batch, std::span<std::int32_t> acc) {
  EngineStatus status = check_call(batch, inputs.size(), batch * input_dim(), acc.size());
  if (status == EngineStatus::kOk && precision != precision_) {
    status = EngineStatus::kBadPrecision;
  }
  // -32768 would break the row bound that keeps the int16 kernels exact (model_view.h).
  for (std::size_t i = 0; status == EngineStatus::kOk && i < batch * input_dim(); ++i) {
    if (inputs[i] < -max_abs_weight(precision)) {
      status = EngineStatus::kQuantizedInputOutOfRange;
    }
  }
  if (status != EngineStatus::kOk) {
    return status;
  }
  const std::size_t dim = input_dim();
  for (std::size_t b = 0; b < batch; ++b) {
    std::memcpy(activations_[0] + b * activation_stride_ * sizeof(T), &inputs[b * dim],
                dim * sizeof(T));
  }
  run_layers(batch);
  copy_accumulators(batch, acc);
  return EngineStatus::kOk;
}

EngineStatus Engine::run_quantized(std::span<const std::int8_t> inputs, std::size_t batch,
                                   std::span<std::int32_t> acc) {
  return run_quantized_as(Precision::kInt8, inputs, batch, acc);
}

EngineStatus Engine::run_quantized(std::span<const std::int16_t> inputs, std::size_t batch,
                                   std::span<std::int32_t> acc) {
  return run_quantized_as(Precision::kInt16, inputs, batch, acc);
}

EngineStatus Engine::infer(std::span<const float> inputs, std::size_t batch, std::span<float> q) {
  const EngineStatus status = check_call(batch, inputs.size(), batch * input_dim(), q.size());
  if (status != EngineStatus::kOk) {
    return status;
  }
  quantize_rows(inputs, batch);
  run_layers(batch);
  const std::size_t out = output_dim();
  for (std::size_t b = 0; b < batch; ++b) {
    const std::int32_t* acc = accumulators_ + b * accumulator_stride_;
    for (std::size_t o = 0; o < out; ++o) {
      q[b * out + o] = static_cast<float>(acc[o]) * out_scale_[o] + out_offset_[o];
    }
  }
  return EngineStatus::kOk;
}

}  // namespace acas::mlp
