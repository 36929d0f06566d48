// Serialises a quantized network into a signed weight blob, format blob::kFormatVersion
// (schemas/blob.md). The
// golden outputs are computed by the runtime engine itself on the reference kernel, so the blob
// pins exactly what the flight code must reproduce.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "offline/export/signing_key.h"
#include "offline/quantize/quantized_model.h"

namespace acas::offline {

struct BlobContents {
  const QuantizedModel* model = nullptr;
  std::vector<float> golden_inputs;  // golden_count x input_dim, physical units
  std::string manifest_json;         // provenance, stored verbatim
  std::uint8_t lookahead_s = 0;      // the header's look-ahead horizon (runtime/core/lookahead)
};

std::vector<std::uint8_t> write_blob(const BlobContents& contents, const SigningKey& key);

// Recomputes the trailer (CRC-32C, digest, signature) over the bytes as they are: write_blob's
// last step, and how tests build signed blobs with deliberately bad contents.
void seal_blob(std::vector<std::uint8_t>& blob, const SigningKey& key);

}  // namespace acas::offline
