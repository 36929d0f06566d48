// The double-DQN learner: one gradient step on a minibatch of transitions, with the online and
// target networks, Adam and the Huber or squared loss. Matrices hold one sample per column, as in
// FloatMlp; buffers are allocated once for the configured batch.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "offline/model/float_mlp.h"

namespace acas::offline {

enum class Loss : std::uint8_t { kHuber, kMse };
enum class TargetUpdate : std::uint8_t { kPeriod, kPolyak };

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
  // Writes every layer's output into acts (acts[0] = normalised input), returns the last.
  static void forward(const FloatMlp& net, const Eigen::MatrixXf& input,
                      std::vector<Eigen::MatrixXf>& acts);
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
};

}  // namespace acas::offline
