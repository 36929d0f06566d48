#include "tools/harness/random_network.h"

#include <algorithm>
#include <cmath>

#include "offline/quantize/fixed_point.h"

namespace acas::harness {
namespace {

// One output row's requantization (hidden) or output affine (last layer), for both precisions:
// saturating multipliers pin outputs at 0 and the top, typical ones aim an accumulator of acc_sd
// at `target` steps, spread over a factor of 4 either way.
void push_row_parameters(offline::QuantizedLayer& layer, bool hidden, bool saturating,
                         double target, double acc_sd, std::mt19937_64& rng) {
  if (!hidden) {
    layer.out_scale.push_back(static_cast<float>(1.0 / acc_sd));
    layer.out_offset.push_back(0.0F);
    return;
  }
  std::uniform_int_distribution<int> extreme(0, 1);
  std::uniform_real_distribution<double> spread(-2.0, 2.0);
  const double m = saturating ? std::ldexp(1.0, -1 - int(extreme(rng)) * 20)
                              : target / acc_sd * std::exp2(spread(rng));
  const offline::FixedMultiplier fixed = offline::encode_multiplier(m);
  layer.multiplier.push_back(fixed.multiplier);
  layer.shift.push_back(fixed.shift);
}

}  // namespace

offline::QuantizedModel random_network(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                                       Values values) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> weight(-127, 127);
  std::uniform_int_distribution<int> extreme(0, 1);
  offline::QuantizedModel model;
  const std::uint16_t in = dims.front();
  model.input_lo.assign(in, -1.0F);
  model.input_hi.assign(in, 1.0F);
  model.input_mean.assign(in, 0.0F);
  model.input_range.assign(in, 1.0F);
  model.input_scale = 1.0F / 127.0F;
  for (std::size_t l = 0; l + 1 < dims.size(); ++l) {
    offline::QuantizedLayer layer;
    layer.inputs = dims[l];
    layer.outputs = dims[l + 1];
    const bool hidden = l + 2 < dims.size();
    layer.weights.resize(std::size_t{layer.inputs} * layer.outputs);
    for (auto& w : layer.weights) {
      w = static_cast<std::int8_t>(values == Values::kSaturating ? (extreme(rng) ? 127 : -127)
                                                                 : weight(rng));
    }
    // A typical accumulator is about sqrt(inputs) * 73 * 73 (uniform int8 has sd 73).
    const double acc_sd = std::sqrt(double(layer.inputs)) * 73.0 * 73.0;
    std::uniform_int_distribution<std::int32_t> bias(
        values == Values::kSaturating ? -mlp::kMaxAbsBias : -static_cast<std::int32_t>(acc_sd),
        values == Values::kSaturating ? mlp::kMaxAbsBias : static_cast<std::int32_t>(acc_sd));
    for (std::uint16_t o = 0; o < layer.outputs; ++o) {
      layer.bias.push_back(bias(rng));
      push_row_parameters(layer, hidden, values == Values::kSaturating, 128.0, acc_sd, rng);
    }
    model.layers.push_back(std::move(layer));
  }
  return model;
}

std::vector<std::uint8_t> random_inputs(std::size_t batch, std::size_t width, std::uint64_t seed,
                                        bool hidden, Values values) {
  std::mt19937_64 rng(seed);
  const int lowest = hidden ? 0 : -127;
  const int highest = hidden ? 255 : 127;
  std::uniform_int_distribution<int> value(lowest, highest);
  std::uniform_int_distribution<int> extreme(0, 1);
  std::vector<std::uint8_t> x(batch * width);
  for (auto& v : x) {
    const int chosen =
        values == Values::kSaturating ? (extreme(rng) != 0 ? highest : lowest) : value(rng);
    v = static_cast<std::uint8_t>(chosen);  // int8 inputs as their two's complement bytes
  }
  return x;
}

offline::QuantizedModel random_network16(const std::vector<std::uint16_t>& dims, std::uint64_t seed,
                                         Values values) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> extreme(0, 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  offline::QuantizedModel model;
  model.precision = mlp::Precision::kInt16;
  const std::uint16_t in = dims.front();
  model.input_lo.assign(in, -1.0F);
  model.input_hi.assign(in, 1.0F);
  model.input_mean.assign(in, 0.0F);
  model.input_range.assign(in, 1.0F);
  model.input_scale = 1.0F / 32767.0F;
  const bool saturating = values == Values::kSaturating;
  for (std::size_t l = 0; l + 1 < dims.size(); ++l) {
    offline::QuantizedLayer layer;
    layer.inputs = dims[l];
    layer.outputs = dims[l + 1];
    const bool hidden = l + 2 < dims.size();
    for (std::uint16_t o = 0; o < layer.outputs; ++o) {
      const std::int32_t bias_limit = saturating ? mlp::kMaxAbsBias : 1 << 20;
      std::uniform_int_distribution<std::int32_t> bias(-bias_limit, bias_limit);
      const std::int32_t b = saturating ? (extreme(rng) ? bias_limit : -bias_limit) : bias(rng);
      // Every |w| <= limit keeps 32767 * sum |w| + |b| inside int32 for either input signedness.
      const double budget = (double(mlp::kMaxAccumulator) - std::abs(double(b))) /
                            (double(mlp::kMaxActivation16) * layer.inputs);
      const int limit = static_cast<int>(std::min(double(mlp::kMaxAbsWeight16), budget));
      const int row_limit =
          saturating ? limit : std::max(1, static_cast<int>(limit * std::exp2(-3.0 * unit(rng))));
      std::uniform_int_distribution<int> weight(-row_limit, row_limit);
      for (std::uint16_t i = 0; i < layer.inputs; ++i) {
        layer.weights16.push_back(static_cast<std::int16_t>(
            saturating ? (extreme(rng) ? row_limit : -row_limit) : weight(rng)));
      }
      layer.bias.push_back(b);
      const double acc_sd = std::sqrt(double(layer.inputs)) * row_limit * 0.58 * 18918.0 + 1.0;
      push_row_parameters(layer, hidden, saturating, 16384.0, acc_sd, rng);
    }
    model.layers.push_back(std::move(layer));
  }
  return model;
}

std::vector<std::int16_t> random_inputs16(std::size_t batch, std::size_t width, std::uint64_t seed,
                                          bool hidden, Values values) {
  std::mt19937_64 rng(seed);
  const int lowest = hidden ? 0 : -mlp::kMaxActivation16;
  const int highest = mlp::kMaxActivation16;
  std::uniform_int_distribution<int> value(lowest, highest);
  std::uniform_int_distribution<int> extreme(0, 1);
  std::vector<std::int16_t> x(batch * width);
  for (auto& v : x) {
    v = static_cast<std::int16_t>(
        values == Values::kSaturating ? (extreme(rng) != 0 ? highest : lowest) : value(rng));
  }
  return x;
}

}  // namespace acas::harness
