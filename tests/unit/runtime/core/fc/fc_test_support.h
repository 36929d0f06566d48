// Shared by the flight-core tests: the flight computer's output frames decoded, and signed blobs
// of small networks whose inputs span the observation's ranges (input_sender.h sends the inputs).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "offline/export/signing_key.h"
#include "offline/quantize/quantized_model.h"
#include "runtime/core/blob/signature.h"
#include "runtime/core/can/frame.h"
#include "runtime/core/can/messages.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/core/obs/observation.h"
#include "tools/harness/input_sender.h"

namespace acas::fc::testing {

// The flight computer's frames of one cycle, decoded (a frame that does not decode fails the
// test).
struct Outputs {
  std::vector<can::AdvisoryMsg> advisories;
  std::vector<can::QValueMsg> qvalues;
  std::vector<std::uint8_t> status_pages;  // in the order sent
  can::StatusReport status;                // assembled from the pages
};
Outputs decode_outputs(std::span<const can::Frame> frames);

// A network at the observation contract (25 inputs, 9 outputs, observation version), random
// weights, inputs normalised over each feature's range so that real encounters move the output.
offline::QuantizedModel observation_network(const std::vector<std::uint16_t>& hidden,
                                            std::uint64_t seed);

struct TestBlob {
  offline::SigningKey key;
  blob::TrustedKeys trusted;
  std::vector<std::uint8_t> bytes;
};
// Signed under a fresh key, flying with look-ahead `lookahead_s` (runtime/core/lookahead).
TestBlob make_blob(const offline::QuantizedModel& model, std::uint8_t lookahead_s = 0);

const mlp::KernelOps& best_kernel();

// A typical geometry: ownship flying north at 200 ft/s, the intruder ahead, closing.
obs::OwnshipState cruising_ownship();
obs::IntruderTrack head_on_intruder(float range_ft = 8000.0F, float rel_up_ft = 0.0F);

}  // namespace acas::fc::testing
