// A sound and complete verifier of a property (property.h) for a float ReLU network:
// branch and bound over input splits with the back-substituted linear bounds of network_bounds.h.
//
// Per box: if every unsafe conjunction has a constraint that the bounds (less their margin)
// show unmet anywhere in the box, the box is safe. Otherwise the box's centre and the corners
// that minimise the live constraints' lower bounds are evaluated by the plain evaluator
// (FloatMlp::forward_normalized, float32); one that meets an unsafe conjunction is the
// counterexample. Otherwise the box is bisected along the input whose width weighs most in the
// live constraint's bound. The answer is
//   holds     every box was shown safe;
//   violated  with an input that the plain evaluator shows unsafe;
//   unknown   the time ran out, or a box reached the float32 resolution of its inputs with its
//             outputs within the rounding margin of the unsafe set's boundary.
// The boxes are shared among worker threads, each working depth first.
#pragma once

#include <Eigen/Core>

#include "offline/model/float_mlp.h"
#include "offline/verify/property.h"
#include "offline/verify/verdict.h"

namespace acas::offline::verify {

// The network is taken from its normalised inputs to its raw outputs, as VNN-LIB's ACAS Xu
// instances are stated. Throws std::invalid_argument when the property's input or output count
// is not the network's.
VerifyResult verify_float(const FloatMlp& model, const Property& property,
                          const VerifyOptions& options);

}  // namespace acas::offline::verify
