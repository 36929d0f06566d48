// A blob as the flight computer arms it: read by the runtime's own loader, verified under one
// trusted public key, its engine initialised on an arena of the flight computer's size. The one
// way offline tools load a blob (acas blob, acas eval, the tune tasks through eval's policies).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/blob/signature.h"
#include "runtime/core/mlp/kernel.h"

namespace acas::offline {

struct ArmedBlob {
  std::vector<std::uint8_t> bytes;  // the loader reads its manifest and names from these
  std::vector<std::byte> arena;
  std::unique_ptr<blob::Loader> loader;  // large (golden-vector scratch): on the heap
};

// `observation`: the observation version the blob must be made for, or blob::kAnyObservation.
// Throws std::runtime_error("rejected: <loader status> (<engine status>)") on any refusal.
ArmedBlob arm_blob(std::vector<std::uint8_t> bytes, const blob::PublicKey& key,
                   std::uint32_t observation, const mlp::KernelOps& kernel);

}  // namespace acas::offline
