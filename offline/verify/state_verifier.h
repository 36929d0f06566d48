// Properties over the encounter state rather than the observation's 25 features: a box of the
// nine numbers obs::build_observation takes (observation_bounds.h), with the previous advisory
// and the alert time fixed, and an unsafe set of the reported outputs. Only observations that
// some encounter produces are in play, where a box of features also holds combinations no
// geometry gives.
//
// Branch and bound over the STATE box: each box's feature box (observation_bounds) is
// normalised as the model normalises (in float, mirrored with outward rounding) and the network
// bounded over it (refutation.h), or for a blob's integer network the engine's quantization of it
// bounded by IntegerBounds (integer_bounds.h); a box not shown safe has its centre state run
// through the real builder and the network's evaluator, and is otherwise bisected, which
// tightens the features' over-approximation too. The boxes are shared among worker threads
// (shared_search.h).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/verify/observation_bounds.h"
#include "offline/verify/property.h"
#include "offline/verify/refutation.h"
#include "offline/verify/verdict.h"
#include "runtime/core/advisory/advisory_state.h"
#include "runtime/core/mlp/engine.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::offline::verify {

// A state property's inputs as a VNN-LIB file declares them: X_0..X_8 the state, X_9 the
// previous advisory's index (0 CLIMB-LEFT ... 4 COC ... 8 DESCEND-RIGHT) and X_10 the seconds
// the alert has lasted, both fixed (equal bounds, whole numbers).
inline constexpr Eigen::Index kStatePropertyInputs = 11;

struct StateProperty {
  std::vector<Box> regions;  // over the kStateCount state variables
  advisory::AdvisoryState advisory;
  Eigen::Index outputs = 0;
  std::vector<Conjunction> unsafe;  // over the reported outputs
  std::string source;
};

// Throws std::invalid_argument, naming the file and the variable, for another input count or a
// previous advisory or alert time that is not fixed to a valid whole number.
StateProperty to_state_property(const Property& stated);

struct StateVerifyResult {
  VerifyResult result;          // a counterexample is a state (kStateCount floats)
  Eigen::VectorXf observation;  // the builder's observation of it
};

// The bounds' side of the search, for any network over the observation: the network's input box
// for a box of features (normalised for a float network, the engine's quantized inputs for a
// blob's), and whether the network's bounds over it refute every unsafe conjunction (if not, the
// live constraint's lower bound over those inputs says which state variable to split). Both are
// called concurrently from the search's threads.
struct StateBounds {
  std::function<Box(const Box& features)> network_box;
  std::function<Refutation(const Box& network_box)> refute;
};

// A float network's (FloatMlp: its normalisation and NetworkBounds), `unsafe` over its reported
// outputs.
StateBounds float_state_bounds(const FloatMlp& network, const std::vector<Conjunction>& unsafe);

// A blob's integer network's (IntegerBounds over the engine's quantization of the feature box's
// ends, monotone in each feature), `unsafe` over the engine's outputs; `view` must outlive it.
StateBounds integer_state_bounds(const mlp::ModelView& view,
                                 const std::vector<Conjunction>& unsafe);

// The search itself. `violates` decides a candidate state by plain evaluation (the real builder,
// the network's evaluator) and writes the outputs it shows; only a state it confirms is a
// counterexample. `unsafe`, over those outputs, says which half of a box to search first.
struct StateSearch {
  StateBounds bounds;
  std::vector<Box> regions;
  advisory::AdvisoryState advisory;
  std::vector<Conjunction> unsafe;
  std::function<bool(const State&, Eigen::VectorXf& outputs)> violates;
  // Random states (uniform over each region, a fixed seed) tried by `violates` before the
  // branch and bound, which itself tries only box centres: a search for counterexamples, no
  // part of a proof.
  std::size_t samples = 0;
};
StateVerifyResult search_states(const StateSearch& search, const VerifyOptions& options);

// The property for `model`: a counterexample's observation, evaluated by FloatMlp::forward_one,
// meets the unsafe set. Throws std::invalid_argument when the model does not take the
// observation or the output counts differ.
StateVerifyResult verify_state(const FloatMlp& model, const StateProperty& property,
                               const VerifyOptions& options, std::size_t samples = 0);

// The property for a blob's integer network, as the runtime engine computes it: `view` its
// tensors (blob::verify of the blob), `engine` the same network armed. Per state box, the
// engine's quantization of the feature box's ends bounds the quantized observation (it is
// monotone in each feature) and IntegerBounds decides it; a counterexample is a state whose
// builder's observation, run through `engine`, meets the unsafe set (over the engine's outputs).
// Throws std::invalid_argument when the network does not take the observation or the output
// counts differ.
StateVerifyResult verify_state_integer(const mlp::ModelView& view, mlp::Engine& engine,
                                       const StateProperty& property, const VerifyOptions& options,
                                       std::size_t samples = 0);

}  // namespace acas::offline::verify
