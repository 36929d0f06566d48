#include "offline/eval/armed_blob.h"

#include <stdexcept>
#include <string>
#include <utility>

#include "runtime/core/config/capacities.h"

namespace acas::offline {

ArmedBlob arm_blob(std::vector<std::uint8_t> bytes, const blob::PublicKey& key,
                   std::uint32_t observation, const mlp::KernelOps& kernel) {
  ArmedBlob armed{std::move(bytes), std::vector<std::byte>(config::kArenaBytes),
                  std::make_unique<blob::Loader>()};
  blob::TrustedKeys trusted;
  trusted.keys[0] = key;
  trusted.count = 1;
  const blob::BlobStatus status =
      armed.loader->load(armed.bytes, trusted, observation, kernel, armed.arena);
  if (status != blob::BlobStatus::kOk) {
    std::string reason = blob::to_string(status);
    if (status == blob::BlobStatus::kModelInvalid) {
      reason += std::string(" (") + mlp::to_string(armed.loader->engine_status()) + ")";
    }
    throw std::runtime_error("rejected: " + reason);
  }
  return armed;
}

}  // namespace acas::offline
