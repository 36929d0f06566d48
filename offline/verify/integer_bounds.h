// The bounds of a blob's integer network over a box of quantized inputs, as the runtime engine
// computes it (schemas/blob.md, "Arithmetic"): exact int64 intervals through the layers, and the
// back-substitution of network_bounds.h through each requantization's linear relaxation, with
// the output affine's float rounding (offline/verify/README.md, "The integer network"). One
// piece of code for every search over the integer network: the inputs' (integer_verifier.h) and
// the encounter states' (state_verifier.h).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "offline/verify/property.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::offline::verify {

// How a property's numbers map onto the engine's physical inputs x and outputs q, per input and
// output: x = input_mean + input_range * X, Y = (q - output_offset) / output_scale (the float
// model's normalisation: VNN-COMP's ACAS Xu convention). Empty vectors: X = x, Y = q.
struct IntegerUnits {
  Eigen::VectorXd input_mean, input_range;
  Eigen::VectorXd output_scale, output_offset;
};

// A box of quantized inputs, lo <= z <= hi per input; `region` the property's input box it lies in.
struct IntBox {
  std::vector<std::int32_t> lo, hi;
  std::size_t region = 0;
};

// What the substituted bounds of a box decided: safe, or the linear lower bound (over [z; 1]) of
// the live conjunction's tightest constraint, which says which input to split and toward which
// end it dips, and the sum of that conjunction's, whose minimising corner is worth a try.
struct IntegerOutcome {
  bool safe = true;
  Eigen::RowVectorXd split_row, corner_row;
  Eigen::RowVectorXd split_influence;  // the split row's LinearLowerBounds::influence
};

class IntegerBounds {
 public:
  // `view` (kept by reference) must outlive this; `unsafe` is over the property's outputs, Y of
  // `units` (whose input vectors are not used here).
  IntegerBounds(const mlp::ModelView& view, std::vector<Conjunction> unsafe, IntegerUnits units);
  ~IntegerBounds();
  IntegerBounds(const IntegerBounds&) = delete;
  IntegerBounds& operator=(const IntegerBounds&) = delete;

  std::size_t inputs() const;
  std::size_t outputs() const;
  // The engine's quantization of physical input i: monotone in x.
  std::int32_t quantize(std::size_t i, float x) const;
  // Per input (and a last 1 for the constant), 1 + the sum of its first-layer weights' magnitudes:
  // which input to split where no substituted bound says.
  const Eigen::RowVectorXd& first_layer_weights() const;
  // Safe by the integer intervals alone: far cheaper than the substitution (tens of microseconds
  // against about a millisecond on ACAS Xu), and enough for many boxes of a few quantized steps.
  bool refuted_by_intervals(const IntBox& box) const;
  // Safe when every unsafe conjunction has a constraint unmet everywhere in the box, by the
  // intervals or by the constraint substituted back through every layer's relaxation.
  IntegerOutcome refuted(const IntBox& box) const;

 private:
  class Impl;
  std::unique_ptr<const Impl> impl_;
};

}  // namespace acas::offline::verify
