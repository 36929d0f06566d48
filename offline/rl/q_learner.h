// The double-DQN learner: one gradient step on a minibatch of transitions, with the online and
// target networks, Adam and the Huber or squared loss. Matrices hold one sample per column, as in
// FloatMlp; buffers are allocated once for the configured batch.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "offline/gemm/bf16_gemm.h"
#include "offline/model/float_mlp.h"

namespace acas::offline {

enum class Loss : std::uint8_t { kHuber, kMse };
enum class TargetUpdate : std::uint8_t { kPeriod, kPolyak };
// The matrix products' arithmetic. kBf16 rounds both operands of every product to bfloat16 and
// sums in fp32 (offline/gemm), twice fp32's multiply-adds per cycle on CPUs with AVX512_BF16;
// weights, gradients' sums, the loss and Adam stay fp32 either way.
enum class Precision : std::uint8_t { kFp32, kBf16 };

struct LearnerConfig {
  double gamma = 0.99;
  double learning_rate = 5e-4;
  Loss loss = Loss::kHuber;
  double huber_delta = 1.0;
  double grad_clip_norm = 10.0;  // global L2 norm; 0 turns clipping off
  double adam_beta1 = 0.9;
  double adam_beta2 = 0.999;
  double adam_epsilon = 1e-8;
  TargetUpdate target_update = TargetUpdate::kPeriod;
  std::uint64_t target_period = 2000;  // updates between hard copies
  double polyak_tau = 0.005;           // per update, for kPolyak
  Precision precision = Precision::kFp32;
};

// A minibatch: obs and next_obs are features x batch (physical units, as the observation
// builder writes them); done marks transitions after which nothing more is bootstrapped.
struct Minibatch {
  Eigen::MatrixXf obs;
  Eigen::MatrixXf next_obs;
  std::vector<std::uint8_t> action;
  Eigen::VectorXf reward;
  std::vector<std::uint8_t> done;
};

struct UpdateStats {
  double loss = 0.0;
  double mean_q = 0.0;  // mean Q(s, a) of the batch
  double grad_norm = 0.0;
};

class QLearner {
 public:
  // Takes the initial online network; the target starts as a copy. Output affine must be the
  // identity (training learns Q directly).
  QLearner(FloatMlp online, const LearnerConfig& config);

  UpdateStats update(const Minibatch& batch);

  const FloatMlp& online() const { return online_; }
  const FloatMlp& target() const { return target_; }
  std::uint64_t updates() const { return updates_; }

  // Everything a checkpoint needs to continue bit for bit.
  struct State {
    FloatMlp online, target;
    std::vector<Eigen::MatrixXf> m_w, v_w;
    std::vector<Eigen::VectorXf> m_b, v_b;
    std::uint64_t updates = 0;
  };
  State state() const;
  void restore(State state);  // throws std::invalid_argument if shapes disagree

 private:
  // Writes every layer's output into acts (acts[0] = normalised input). In kBf16, `packed`
  // holds net's weights as gemm operands.
  void forward(const FloatMlp& net, const std::vector<gemm::PackedA>& packed,
               const Eigen::MatrixXf& input, std::vector<Eigen::MatrixXf>& acts);
  // kBf16 runs the products of the hidden-to-hidden layers in bf16 (99 % of the multiply-adds
  // on the paper's network); the input layer's (the observation's precision) and the output
  // layer's (the Q-values, whose small differences pick the action) stay fp32.
  bool in_bf16(std::size_t layer) const {
    return config_.precision == Precision::kBf16 && layer > 0 && layer + 1 < online_.num_layers();
  }
  // kBf16: rounds and packs the weights the update multiplies by, spread over the workers.
  void pack_weights(int threads);
  void apply_adam(double clip_scale);

  FloatMlp online_;
  FloatMlp target_;
  LearnerConfig config_;
  std::uint64_t updates_ = 0;
  std::vector<Eigen::MatrixXf> m_w_, v_w_, g_w_;
  std::vector<Eigen::VectorXf> m_b_, v_b_, g_b_;
  // Scratch, reused across updates.
  Eigen::MatrixXf both_;  // [obs | next_obs]
  std::vector<Eigen::MatrixXf> acts_, target_acts_;
  Eigen::MatrixXf grad_, grad_prev_;
  Eigen::VectorXf column_norms_;  // squared norms of dW's columns, the gradient norm's terms
  // kBf16 operands: online W (forward), online W^T (the gradient's way back), target W (packed
  // again only after the target changes) and the output gradient of the layer at hand (dW).
  std::vector<gemm::PackedA> online_w_, online_wt_, target_w_;
  bool target_packed_ = false;
  gemm::PackedA grad_packed_;
  std::vector<gemm::Workspace> workspaces_;  // one per worker
};

}  // namespace acas::offline
