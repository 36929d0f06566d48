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
  // How the advisory is read off a row (argmax of Q-values, argmin of costs).
  virtual mlp::OutputRule rule() const = 0;
  // The look-ahead horizon this policy flies with (runtime/core/lookahead), s; 0: none. The
  // evaluator then builds rows_per_intruder rows per decision and chooses over them with the
  // flight core's multi-threat rule.
  virtual std::uint8_t lookahead_s() const = 0;
  virtual std::string describe() const = 0;
};

using PolicyFactory = std::function<std::unique_ptr<Policy>()>;

// Never alerts: P(NMAC) of this policy is the unequipped rate the risk ratio divides by.
PolicyFactory unequipped_policy();

// The float network through Eigen, flown with look-ahead `lookahead_s`. The model must outlive
// the policies.
PolicyFactory float_policy(const FloatMlp& model, std::uint8_t lookahead_s = 0);

// The int8 network through the runtime engine on `kernel`, flown with look-ahead `lookahead_s`
// (what a blob exported with it flies). The quantized model must outlive the policies.
PolicyFactory int8_policy(const QuantizedModel& model, const mlp::KernelOps& kernel,
                          std::uint8_t lookahead_s = 0);

// A signed blob, verified and armed through the runtime loader (golden vectors included) in each
// policy instance, exactly as the flight computer loads it, and flown with the look-ahead its
// header carries. Throws std::runtime_error with the loader's status if it refuses the blob.
PolicyFactory blob_policy(std::vector<std::uint8_t> blob, const blob::PublicKey& key,
                          const mlp::KernelOps& kernel);

// Throws std::invalid_argument for a look-ahead horizon beyond lookahead::kMaxHorizonS.
void check_lookahead(std::uint8_t lookahead_s);

// Checks a network against the observation contract: input width, output width, observation
// version. Throws std::runtime_error naming `source` and the mismatch.
void check_observation_contract(std::size_t inputs, std::size_t outputs,
                                std::uint32_t observation_version, const std::string& source);

}  // namespace acas::offline
