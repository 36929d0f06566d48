// Left-right symmetry of a policy: an encounter mirrored across the ownship's track, with the
// previous advisory's horizontal sense swapped, should give the advisory with LEFT and RIGHT
// swapped. A relational property of two evaluations, decided as a plain one of a product
// network: the model beside a copy of itself that reads the mirrored observation.
//
// Mirroring negates the east components of every velocity and of the relative position (a
// reflection across north: the track frame's y, vy, sin_bearing and sin_rel_heading change sign,
// the rest do not). The builder's float operations commute with that negation exactly (round to
// nearest is symmetric), so the mirrored state's observation is the observation with those
// features negated and prev_left / prev_right swapped, bit for bit; with a normalisation
// symmetric in them, the copy's first layer is the model's with columns negated and swapped,
// exact in float.
#pragma once

#include <cstdint>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/quantize/quantized_model.h"
#include "offline/verify/state_verifier.h"

namespace acas::offline::verify {

State mirror(const State& s);
std::uint8_t mirror_action(std::uint8_t action);
advisory::AdvisoryState mirror(const advisory::AdvisoryState& a);

// Outputs [Q(o); Q(mirrored o)], 2 x model.output_dim(). Throws std::invalid_argument when the
// model's normalisation is not symmetric (mean 0 and lo = -hi for the negated features, equal
// ranges for prev_left and prev_right), naming the feature.
FloatMlp mirrored_pair(const FloatMlp& model);

// Over the pair's outputs: some advisory a is among the best at o while another is strictly
// better than mirror_action(a) at the mirror. Its absence means the mirror's best advisories are
// the mirrors of the best at o. Where two advisories tie (a decision boundary) the bounds, which
// take each constraint alone, cannot refute it: a region that a boundary crosses stays unknown
// (offline/verify/README.md).
std::vector<Conjunction> asymmetry(mlp::OutputRule rule, Eigen::Index advisories);

// Decides the symmetry over `regions` of states with `advisory` fixed. A counterexample is a
// state whose advisory (FloatMlp::select of its observation's outputs) mirrored differs from the
// advisory of the mirrored state; its outputs are both Q vectors, the state's first.
StateVerifyResult verify_symmetry(const FloatMlp& model, const std::vector<Box>& regions,
                                  const advisory::AdvisoryState& advisory,
                                  const VerifyOptions& options, std::size_t samples = 0);

// The same pair for a blob's integer network: the first layer twice, the second time with its
// columns negated and swapped (exact in integers), the later layers block diagonal. The engine's
// input quantization is symmetric (rounding half away from zero, saturation at +-top), so with a
// symmetric normalisation the copy reads exactly the mirrored observation's quantized input.
// Throws std::invalid_argument as the float one does.
QuantizedModel mirrored_pair(const mlp::ModelView& view);

// The symmetry decided on a blob's integer network as the runtime engine computes it: `view` its
// tensors, `engine` the same network armed. A counterexample is a state whose advisory
// (mlp::select_output of the engine's outputs) mirrored differs from the mirrored state's.
StateVerifyResult verify_symmetry_integer(const mlp::ModelView& view, mlp::Engine& engine,
                                          const std::vector<Box>& regions,
                                          const advisory::AdvisoryState& advisory,
                                          const VerifyOptions& options, std::size_t samples = 0);

}  // namespace acas::offline::verify
