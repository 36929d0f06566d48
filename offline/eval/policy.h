// Advisory policies the closed loop can fly: the int8 network exactly as the flight computer runs
// it (runtime engine, from a verified blob or a quantized model), the float network (the training
// oracle), and the unequipped baseline that never alerts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/quantize/quantized_model.h"
#include "runtime/core/blob/signature.h"
#include "runtime/core/mlp/engine.h"
#include "runtime/core/mlp/kernel.h"

namespace acas::offline {

// One instance per thread: decide() may keep scratch state.
class Policy {
 public:
  virtual ~Policy() = default;
  // observations: batch rows of obs::kFeatureCount floats; writes batch actions (0..8) and, when
  // q is not empty, batch rows of 9 Q-values.
  virtual void decide(std::span<const float> observations, std::size_t batch,
                      std::span<std::uint8_t> actions, std::span<float> q) = 0;
  // Largest batch decide() takes at once.
  virtual std::size_t max_batch() const = 0;
  virtual std::string describe() const = 0;
};

using PolicyFactory = std::function<std::unique_ptr<Policy>()>;

// Never alerts: P(NMAC) of this policy is the unequipped rate the risk ratio divides by.
PolicyFactory unequipped_policy();

// The float network through Eigen. The model must outlive the policies.
PolicyFactory float_policy(const FloatMlp& model);

// The int8 network through the runtime engine on `kernel`. The quantized model must outlive the
// policies.
PolicyFactory int8_policy(const QuantizedModel& model, const mlp::KernelOps& kernel);

// A signed blob, verified and armed through the runtime loader (golden vectors included) in each
// policy instance, exactly as the flight computer loads it. Throws std::runtime_error with the
// loader's status if it refuses the blob.
PolicyFactory blob_policy(std::vector<std::uint8_t> blob, const blob::PublicKey& key,
                          const mlp::KernelOps& kernel);

// Checks a network against the observation contract: input width, output width, observation
// version. Throws std::runtime_error naming `source` and the mismatch.
void check_observation_contract(std::size_t inputs, std::size_t outputs,
                                std::uint32_t observation_version, const std::string& source);

}  // namespace acas::offline
