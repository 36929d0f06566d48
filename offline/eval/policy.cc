#include "offline/eval/policy.h"

#include <algorithm>
#include <stdexcept>

#include "offline/eval/armed_blob.h"
#include "offline/quantize/quantize.h"
#include "runtime/core/advisory/actions.h"
#include "runtime/core/blob/blob_loader.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/obs/observation.h"
#include "runtime/core/threat/multi_threat.h"

namespace acas::offline {

namespace {

constexpr std::size_t kActions = advisory::kActionCount;

class Unequipped final : public Policy {
 public:
  void decide(std::span<const float>, std::size_t batch, std::span<std::uint8_t> actions,
              std::span<float> q) override {
    std::fill_n(actions.begin(), batch, advisory::kClearOfConflict);
    std::fill(q.begin(), q.end(), 0.0F);
  }
  std::size_t max_batch() const override { return config::kMaxBatch; }
  mlp::OutputRule rule() const override { return mlp::OutputRule::kArgMax; }
  std::uint8_t lookahead_s() const override { return 0; }
  std::string describe() const override { return "unequipped (always COC)"; }
};

std::string with_lookahead(std::string what, std::uint8_t lookahead_s) {
  return lookahead_s == 0 ? what : what + ", look-ahead " + std::to_string(lookahead_s) + " s";
}

class FloatPolicy final : public Policy {
 public:
  FloatPolicy(const FloatMlp& model, std::uint8_t lookahead_s)
      : model_(&model), lookahead_s_(lookahead_s) {}
  void decide(std::span<const float> observations, std::size_t batch,
              std::span<std::uint8_t> actions, std::span<float> q) override {
    const auto n = static_cast<Eigen::Index>(batch);
    const Eigen::Map<const Eigen::MatrixXf> x(observations.data(),
                                              static_cast<Eigen::Index>(obs::kFeatureCount), n);
    const Eigen::MatrixXf out = model_->forward(x);
    for (Eigen::Index b = 0; b < n; ++b) {
      actions[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(model_->select(out.col(b)));
    }
    if (!q.empty()) {
      std::copy_n(out.data(), batch * kActions, q.begin());
    }
  }
  std::size_t max_batch() const override { return 1024; }
  mlp::OutputRule rule() const override { return model_->rule(); }
  std::uint8_t lookahead_s() const override { return lookahead_s_; }
  std::string describe() const override { return with_lookahead("float (Eigen)", lookahead_s_); }

 private:
  const FloatMlp* model_;
  std::uint8_t lookahead_s_;
};

// Shared by the quantized-model and blob policies: the engine as it flies, batched.
class EnginePolicy : public Policy {
 public:
  void decide(std::span<const float> observations, std::size_t batch,
              std::span<std::uint8_t> actions, std::span<float> q) override {
    const std::span<float> out(q_.data(), batch * kActions);
    const mlp::EngineStatus status =
        engine().infer(observations.first(batch * obs::kFeatureCount), batch, out);
    if (status != mlp::EngineStatus::kOk) {
      throw std::runtime_error(std::string("int8 inference failed: ") + mlp::to_string(status));
    }
    // Each row is one encounter's single intruder: the flight core's multi-threat rule with one
    // threat, so that the evaluator and the flight computer cannot choose differently.
    for (std::size_t b = 0; b < batch; ++b) {
      threat::Choice choice;
      const threat::ThreatStatus chosen =
          threat::choose(out.subspan(b * kActions, kActions), 1, engine().rule(), {}, choice);
      if (chosen != threat::ThreatStatus::kOk) {
        throw std::runtime_error(std::string("advisory choice failed: ") +
                                 threat::to_string(chosen));
      }
      actions[b] = choice.action;
    }
    if (!q.empty()) {
      std::copy(out.begin(), out.end(), q.begin());
    }
  }
  std::size_t max_batch() const override { return config::kMaxBatch; }

 protected:
  virtual mlp::Engine& engine() = 0;
  std::vector<std::byte> arena_;

 private:
  std::array<float, config::kMaxBatch * kActions> q_{};
};

class Int8Policy final : public EnginePolicy {
 public:
  Int8Policy(const QuantizedModel& model, const mlp::KernelOps& kernel, std::uint8_t lookahead_s)
      : kernel_(&kernel), lookahead_s_(lookahead_s) {
    const mlp::ModelView view = model.view();
    arena_.resize(mlp::arena_bytes_needed(view, kernel));
    const mlp::EngineStatus status = engine_.init(view, kernel, arena_);
    if (status != mlp::EngineStatus::kOk) {
      throw std::runtime_error(std::string("the runtime engine refuses the model: ") +
                               mlp::to_string(status));
    }
  }
  mlp::OutputRule rule() const override { return engine_.rule(); }
  std::uint8_t lookahead_s() const override { return lookahead_s_; }
  std::string describe() const override {
    return with_lookahead(std::string(to_string(engine_.precision())) +
                              " (runtime engine, kernel " + mlp::to_string(kernel_->id) + ")",
                          lookahead_s_);
  }

 private:
  mlp::Engine& engine() override { return engine_; }
  mlp::Engine engine_;
  const mlp::KernelOps* kernel_;
  std::uint8_t lookahead_s_;
};

class BlobPolicy final : public EnginePolicy {
 public:
  BlobPolicy(const std::vector<std::uint8_t>& blob, const blob::PublicKey& key,
             const mlp::KernelOps& kernel)
      : armed_(arm_blob(blob, key, obs::kObservationVersion, kernel)), kernel_(&kernel) {
    check_observation_contract(engine().input_dim(), engine().output_dim(),
                               obs::kObservationVersion, "blob");
  }
  mlp::OutputRule rule() const override { return armed_.loader->engine().rule(); }
  std::uint8_t lookahead_s() const override { return armed_.loader->header().lookahead_s; }
  std::string describe() const override {
    return with_lookahead(std::string(to_string(armed_.loader->engine().precision())) +
                              " blob (runtime loader, kernel " + mlp::to_string(kernel_->id) + ")",
                          lookahead_s());
  }

 private:
  mlp::Engine& engine() override { return armed_.loader->engine(); }
  ArmedBlob armed_;
  const mlp::KernelOps* kernel_;
};

}  // namespace

void check_observation_contract(std::size_t inputs, std::size_t outputs,
                                std::uint32_t observation_version, const std::string& source) {
  if (inputs != obs::kFeatureCount || outputs != kActions ||
      observation_version != obs::kObservationVersion) {
    throw std::runtime_error(
        source + ": the network takes " + std::to_string(inputs) + " inputs, gives " +
        std::to_string(outputs) + " outputs and was made for observation version " +
        std::to_string(observation_version) + "; the advisory loop needs " +
        std::to_string(obs::kFeatureCount) + " inputs, " + std::to_string(kActions) +
        " outputs and version " + std::to_string(obs::kObservationVersion) +
        " (schemas/observation.md): use a model trained by acas train");
  }
}

void check_lookahead(std::uint8_t lookahead_s) {
  if (lookahead_s > lookahead::kMaxHorizonS) {
    throw std::invalid_argument("look-ahead " + std::to_string(lookahead_s) + " s is beyond the " +
                                std::to_string(lookahead::kMaxHorizonS) +
                                " s the flight code flies (schemas/blob.md, lookahead_s)");
  }
}

PolicyFactory unequipped_policy() {
  return [] { return std::make_unique<Unequipped>(); };
}

PolicyFactory float_policy(const FloatMlp& model, std::uint8_t lookahead_s) {
  check_observation_contract(static_cast<std::size_t>(model.input_dim()),
                             static_cast<std::size_t>(model.output_dim()),
                             model.observation_version(), "float model");
  check_lookahead(lookahead_s);
  return [&model, lookahead_s] { return std::make_unique<FloatPolicy>(model, lookahead_s); };
}

PolicyFactory int8_policy(const QuantizedModel& model, const mlp::KernelOps& kernel,
                          std::uint8_t lookahead_s) {
  check_lookahead(lookahead_s);
  return [&model, &kernel, lookahead_s] {
    return std::make_unique<Int8Policy>(model, kernel, lookahead_s);
  };
}

PolicyFactory blob_policy(std::vector<std::uint8_t> blob, const blob::PublicKey& key,
                          const mlp::KernelOps& kernel) {
  BlobPolicy check(blob, key, kernel);  // refuse a bad blob now, not inside a worker thread
  return [blob = std::move(blob), key, &kernel] {
    return std::make_unique<BlobPolicy>(blob, key, kernel);
  };
}

}  // namespace acas::offline
