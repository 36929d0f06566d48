#include "offline/quantize/quantized_model.h"

#include <stdexcept>

namespace acas::offline {

mlp::ModelView QuantizedModel::view() const {
  if (layers.size() > config::kMaxLayers) {
    throw std::invalid_argument("model has " + std::to_string(layers.size()) +
                                " layers; the runtime holds at most " +
                                std::to_string(config::kMaxLayers));
  }
  mlp::ModelView v;
  v.num_layers = static_cast<std::uint16_t>(layers.size());
  v.input = mlp::InputView{input_lo.data(), input_hi.data(), input_mean.data(), input_range.data(),
                           input_scale};
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const QuantizedLayer& q = layers[l];
    v.layers[l] = mlp::LayerView{q.inputs,
                                 q.outputs,
                                 q.weights.empty() ? nullptr : q.weights.data(),
                                 q.weights16.empty() ? nullptr : q.weights16.data(),
                                 q.bias.data(),
                                 q.multiplier.empty() ? nullptr : q.multiplier.data(),
                                 q.shift.empty() ? nullptr : q.shift.data(),
                                 q.out_scale.empty() ? nullptr : q.out_scale.data(),
                                 q.out_offset.empty() ? nullptr : q.out_offset.data()};
  }
  v.rule = rule;
  v.precision = precision;
  return v;
}

}  // namespace acas::offline
