// A sound and complete verifier of a property (property.h) for the integer network of a blob, as
// the runtime engine computes it (schemas/blob.md, "Arithmetic"): input quantization, integer
// layers with per-row requantization (rounding, ReLU, saturation), the output affine in float.
//
// The engine's input quantization is monotone in each input, so the inputs of a property's box
// reach exactly a box of quantized inputs, bounded by the quantized ends of the box's float
// range. The search is a branch and bound over that integer box:
//   - a box is bounded by back-substitution (network_bounds.h) through the integer layers, each
//     requantization relaxed linearly in its accumulator with its rounding as a +-1/2 term, and
//     each accumulator's bounds intersected with its exact int64 interval; the output affine is
//     bounded with its float rounding. If every unsafe conjunction has a constraint unmet over
//     the whole box, the box is safe;
//   - otherwise its centre and the corner that minimises the live conjunction's bounds are
//     evaluated, and the box is split in two along the input whose width weighs most in the
//     live constraint's linear bound, the half where that bound dips lower searched first;
//   - a single quantized point is decided exactly: a physical float input that quantizes to it
//     (found by bisection over the floats of the box, since quantization is monotone) is run
//     through the runtime engine; no such input means the point is unreachable.
// So every answer is the engine's own: `violated` comes with a physical input that the engine,
// run on the verified blob, shows unsafe; `holds` means no input of the region is unsafe; and
// `unknown` only when the time runs out. The boxes are shared among worker threads
// (shared_search.h); the engine, one arena, evaluates for one thread at a time.
#pragma once

#include <Eigen/Core>

#include "offline/verify/integer_bounds.h"
#include "offline/verify/property.h"
#include "offline/verify/verdict.h"
#include "runtime/core/mlp/engine.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::offline::verify {

struct IntegerVerifyResult {
  VerifyResult result;  // counterexample and outputs in the property's units (X and Y)
  // The engine's side of a counterexample: the physical input and what it quantized it to.
  Eigen::VectorXf physical_input;
  Eigen::VectorXi quantized_input;
};

// `view`: the network's tensors (blob::verify of the blob); `engine`: the same network armed
// (its evaluation decides every point). Throws std::invalid_argument when the property's input
// or output count is not the network's or the units' vectors have the wrong size.
IntegerVerifyResult verify_integer(const mlp::ModelView& view, mlp::Engine& engine,
                                   const Property& property, const IntegerUnits& units,
                                   const VerifyOptions& options);

}  // namespace acas::offline::verify
