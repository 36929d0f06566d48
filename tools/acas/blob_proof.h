// A blob's integer network opened for proof, and VNN-LIB properties decided on it: what `acas
// verify --pubkey` does for one property and `acas export --property` runs as gates before it
// writes a blob (schemas/blob.md, "Manifest": `properties`).
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "offline/eval/armed_blob.h"
#include "offline/verify/integer_verifier.h"
#include "offline/verify/state_verifier.h"
#include "runtime/core/mlp/kernel.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::cli {

// Verified and armed as the flight computer arms it, with its tensors and its manifest. `name`
// (the file, or what is being exported) is in every refusal.
struct BlobUnderProof {
  std::string name;
  offline::ArmedBlob armed;
  mlp::ModelView view;
  nlohmann::json manifest;
};
BlobUnderProof open_for_proof(std::vector<std::uint8_t> bytes, const blob::PublicKey& key,
                              const mlp::KernelOps& kernel, const std::string& name);

// The units a property file is stated in: normalised inputs and raw outputs through the
// manifest's network_units (VNN-COMP's convention), physical inputs and the engine's outputs, or
// encounter states through the observation builder and the engine's outputs
// (offline/verify/state_verifier.h).
enum class PropertyUnits { kNetwork, kPhysical, kState };
const char* to_string(PropertyUnits units);
struct PropertyFile {
  std::string path;
  PropertyUnits units = PropertyUnits::kNetwork;
};

// Random states a state property tries before its branch and bound (`acas verify --samples`'s
// default): a search for counterexamples, no part of a proof.
inline constexpr std::size_t kStateSamples = 10000;

// The property decided on the blob's integer network on `threads` worker threads (0: one per
// core); `physical`: physical inputs and the engine's outputs, else network units. Throws
// std::invalid_argument for network units on a blob whose manifest records none.
offline::verify::IntegerVerifyResult prove(BlobUnderProof& blob,
                                           const offline::verify::Property& property, bool physical,
                                           double timeout_seconds, unsigned threads);

// The state property decided on the blob's integer network, after `samples` random states, on
// `threads` worker threads (0: one per core).
offline::verify::StateVerifyResult prove_state(BlobUnderProof& blob,
                                               const offline::verify::StateProperty& property,
                                               double timeout_seconds, std::size_t samples,
                                               unsigned threads);

// The mirror symmetry (offline/verify/symmetry.h) over the property's regions, decided the same
// way.
offline::verify::StateVerifyResult prove_symmetry(BlobUnderProof& blob,
                                                  const offline::verify::StateProperty& property,
                                                  double timeout_seconds, std::size_t samples,
                                                  unsigned threads);

// "X_0 = 0.1, X_1 = -0.2, ...": a witness vector as `acas verify` and the gates print it.
std::string vector_text(const char* symbol, const Eigen::VectorXd& v);

// Every property decided on the blob, each with `timeout_seconds` on one worker thread per core,
// printed as a table. A violated
// property ends the export: std::runtime_error naming it and `output`, which is left untouched,
// after the engine's witness (an input, or a state) is printed. Returns the manifest's record, one
// entry per property: the file and its SHA-256, the units, the result, the time, the boxes, the
// timeout.
nlohmann::json enforce_property_gates(BlobUnderProof& blob, const std::vector<PropertyFile>& files,
                                      double timeout_seconds, const std::string& output);

}  // namespace acas::cli
