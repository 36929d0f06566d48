// Post-training int8 quantization of a FloatMlp into the runtime's fixed-point format.
//
// - Input: one scale (the runtime's input_scale); with recenter_inputs each input's [lo, hi] is
//   normalised onto [-1, 1] (folded exactly into the first layer) and the scale is 1 / 127,
//   otherwise it is max |normalised input| / 127 on the calibration set.
// - Hidden activations: a step per channel s_out[o], from the post-ReLU calibration activations
//   (ActivationCalibration, channel_equalization); the runtime realises it through the
//   per-channel multiplier, and the next layer folds each input's step into its weights.
// - Weights: symmetric, per output channel, on the folded weights W[o,i] * s_in[i]:
//   t[o] = max_i |W[o,i] s_in[i]| / 127 (for the first layer t[o] = s_w[o] * s_in with
//   s_w[o] = max|W[o,:]| / 127), w_q in [-127, 127], never -128; rounded to nearest or by GPTQ.
// - Biases: int32 at scale t[o], within the runtime's |b| <= 2^24 (BiasOverflow).
// - Hidden requantization: m[o] = t[o] / s_out[o], encoded by encode_multiplier().
// - Output layer: out_scale[o] = t[o] * affine.scale[o], out_offset[o] = affine.offset[o].
//
// Defaults, chosen by the agreement they give on the two public ACAS Xu networks (100,000
// uniform random inputs, calibrated on 10,000 others;
// tests/unit/offline/quantize/quantize_accuracy_test): per-tensor max calibration with nearest
// rounding
// agrees on 92.4 % / 95.0 %; GPTQ rounding, 99.99th percentile and channel_equalization 0.75
// reach 97.3 % / 97.6 %. Re-centred inputs, GPTQ act-order and QuantizeOptions::search (a grid
// scored on its own validation seed) reach 98.10 % / 98.39 % (1_1 / 3_3).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/quantize/quantized_model.h"

namespace acas::offline {

enum class ActivationCalibration {
  kMax,         // the largest activation seen: nothing saturates on the calibration set
  kPercentile,  // the given percentile of the positive activations: finer steps, rare saturation
};

enum class BiasOverflow {
  kWidenWeightScale,  // coarsen that channel's weight scale until its bias fits (exact bias)
  kClamp,             // keep the weight scale, clamp the bias to +-2^24 (reported)
  kThrow,             // std::invalid_argument naming the layer and channel
};

// The network's arithmetic (mlp::Precision). kAuto: int8 where its advisories agree with the
// float network's on at least auto_int8_agreement of the validation set, else int16.
enum class PrecisionChoice { kInt8, kInt16, kAuto };
const char* to_string(PrecisionChoice choice);
const char* to_string(mlp::Precision precision);

enum class WeightRounding {
  kNearest,        // each weight to its nearest step
  kErrorFeedback,  // GPTQ: round column by column, compensating on the calibration inputs
};

struct QuantizeOptions {
  ActivationCalibration activation = ActivationCalibration::kPercentile;
  double percentile = 99.99;  // for kPercentile, in (0, 100]
  // The calibration value is multiplied by this before it is mapped to the top step: room for
  // activations beyond those calibrated on, at the price of log2(headroom) bits of resolution.
  // Only int16 has bits to spare (its search tries 1, 2 and 4).
  double activation_headroom = 1.0;
  BiasOverflow bias_overflow = BiasOverflow::kWidenWeightScale;
  // Hidden activation steps: 0 = one step per tensor, 1 = one per channel (each channel's own
  // calibration value maps to 255), in between a geometric blend of the two. The runtime applies
  // a per-channel multiplier, and the next layer folds each input's step into its weights, so any
  // choice runs unchanged on every kernel.
  double channel_equalization = 0.75;
  // Remove each channel's mean error on the calibration set from its bias (see quantize.cc).
  bool bias_correction = false;
  WeightRounding weight_rounding = WeightRounding::kErrorFeedback;
  // Refit each layer after the first by least squares to the inputs the runtime gives it.
  bool refit = false;
  // kErrorFeedback: round the inputs with the largest calibration energy first (GPTQ act-order).
  bool gptq_act_order = true;
  // Re-centre each input's normalisation on [lo, hi] (mean (lo+hi)/2, range (hi-lo)/2), folded
  // exactly into the first layer, so each input uses all int8 levels (see quantize.cc).
  bool recenter_inputs = true;
  // Per-model search (see quantize.cc): quantize under each setting of a small fixed grid
  // (activation percentile x channel_equalization x bias_correction, GPTQ rounding) and keep the
  // one whose advisories agree most often with the float network's on a validation set of
  // search_samples uniform random inputs in [lo, hi] drawn with search_seed (never a test seed).
  // The fields above that the grid covers are then ignored. Deterministic.
  bool search = false;
  std::size_t search_samples = 20'000;
  // The validation set is cut to search_mac_budget / (the network's multiply-adds per input), at
  // least 2,000 inputs, and the calibration set to the same count, at least 4,096 (evenly spaced
  // columns), so that a candidate's cost does not grow with the network.
  double search_mac_budget = 8e9;
  // Where the calibration set is larger than screen_mac_budget affords (at least 1,024 columns),
  // every setting is screened on that many evenly spaced columns and the search_finalists best
  // are quantized on the whole set, so that the whole search's cost does not grow with it either.
  double screen_mac_budget = 2e9;
  std::size_t search_finalists = 3;
  std::uint64_t search_seed = 0x5EA2C4;
  PrecisionChoice precision = PrecisionChoice::kInt8;  // the export recipe asks for kAuto
  double auto_int8_agreement = 0.9995;
};

struct LayerQuantization {
  Eigen::VectorXd input_scale;      // real value of one step of each input
  Eigen::VectorXd output_scale;     // hidden layers: real value of one step of each output
  double calibration_value = 0.0;   // hidden layers: the tensor's activation mapped to 255
  double calibration_max = 0.0;     // hidden layers: the largest activation seen
  double saturated_fraction = 0.0;  // hidden layers: share of calibration activations > 255 steps
  // Per output channel: real value of one accumulator step, max_i |W[o,i] * input_scale[i]| / 127
  // (for the first layer, input_scale is the same for every input: s_w[o] * s_in).
  std::vector<double> channel_scale;
  std::size_t clamped_biases = 0;      // BiasOverflow::kClamp
  std::size_t widened_channels = 0;    // BiasOverflow::kWidenWeightScale
  std::size_t dead_channels = 0;       // multiplier 0
  double bias_correction_steps = 0.0;  // largest bias change made by bias_correction
};

struct QuantizeDiagnostics {
  std::vector<LayerQuantization> layers;
  // QuantizeOptions::search: the options kept and their agreement on the validation set.
  QuantizeOptions chosen;
  mlp::Precision precision = mlp::Precision::kInt8;  // the one the model has
  double validation_agreement = 0.0;                 // of the model returned
  double int8_validation_agreement = 0.0;            // PrecisionChoice::kAuto: what int8 reached
  std::size_t validation_samples = 0;
  std::size_t candidates = 0;
  std::size_t clamped_biases = 0;
  std::size_t widened_channels = 0;
};

// calibration: input_dim() x samples in physical units (at least one sample). Throws
// std::invalid_argument if the model exceeds the runtime's capacities (config/capacities.h),
// the calibration matrix has the wrong shape, or (kThrow) a bias does not fit.
QuantizedModel quantize(const FloatMlp& model, const Eigen::MatrixXf& calibration,
                        const QuantizeOptions& options = {},
                        QuantizeDiagnostics* diagnostics = nullptr);

}  // namespace acas::offline
