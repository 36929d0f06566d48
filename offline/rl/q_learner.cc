#include "offline/rl/q_learner.h"

#include <cmath>
#include <stdexcept>

namespace acas::offline {

QLearner::QLearner(FloatMlp online, const LearnerConfig& config)
    : online_(std::move(online)), target_(online_), config_(config) {
  const OutputAffine& out = online_.output();
  if (!(out.scale.array() == 1.0F).all() || !(out.offset.array() == 0.0F).all()) {
    throw std::invalid_argument("QLearner: the network's output affine must be the identity");
  }
  for (const DenseLayer& layer : online_.layers()) {
    m_w_.push_back(Eigen::MatrixXf::Zero(layer.weights.rows(), layer.weights.cols()));
    m_b_.push_back(Eigen::VectorXf::Zero(layer.bias.size()));
  }
  v_w_ = m_w_;
  g_w_ = m_w_;
  v_b_ = m_b_;
  g_b_ = m_b_;
}

void QLearner::forward(const FloatMlp& net, const Eigen::MatrixXf& input,
                       std::vector<Eigen::MatrixXf>& acts) {
  const std::size_t n = net.num_layers();
  acts.resize(n + 1);
  acts[0] = net.normalize(input);
  for (std::size_t l = 0; l < n; ++l) {
    const DenseLayer& layer = net.layers()[l];
    acts[l + 1].noalias() = layer.weights * acts[l];
    acts[l + 1].colwise() += layer.bias;
    if (l + 1 < n) {
      acts[l + 1] = acts[l + 1].cwiseMax(0.0F);
    }
  }
}

UpdateStats QLearner::update(const Minibatch& batch) {
  const Eigen::Index b = batch.obs.cols();
  const std::size_t layers = online_.num_layers();
  // One pass of the online network over s and s' together: one product of twice the width is
  // faster than two, and the gradient only reads the first b columns.
  both_.resize(batch.obs.rows(), 2 * b);
  both_.leftCols(b) = batch.obs;
  both_.rightCols(b) = batch.next_obs;
  forward(online_, both_, acts_);
  forward(target_, batch.next_obs, target_acts_);
  const Eigen::MatrixXf& q = acts_[layers];
  const Eigen::MatrixXf& q_target = target_acts_[layers];

  grad_.setZero(q.rows(), b);
  UpdateStats stats;
  for (Eigen::Index j = 0; j < b; ++j) {
    Eigen::Index best = 0;
    q.col(b + j).maxCoeff(&best);  // double DQN: the online net picks, the target net values
    const double bootstrap =
        batch.done[static_cast<std::size_t>(j)] != 0 ? 0.0 : config_.gamma * q_target(best, j);
    const double y = batch.reward[j] + bootstrap;
    const Eigen::Index a = batch.action[static_cast<std::size_t>(j)];
    const double delta = q(a, j) - y;
    double dloss = delta;
    if (config_.loss == Loss::kHuber && std::fabs(delta) > config_.huber_delta) {
      stats.loss += config_.huber_delta * (std::fabs(delta) - 0.5 * config_.huber_delta);
      dloss = delta > 0 ? config_.huber_delta : -config_.huber_delta;
    } else {
      stats.loss += 0.5 * delta * delta;
    }
    stats.mean_q += q(a, j);
    grad_(a, j) = static_cast<float>(dloss / static_cast<double>(b));
  }
  stats.loss /= static_cast<double>(b);
  stats.mean_q /= static_cast<double>(b);

  double norm2 = 0.0;
  for (std::size_t l = layers; l-- > 0;) {
    const auto input = acts_[l].leftCols(b);
    g_w_[l].noalias() = grad_ * input.transpose();
    g_b_[l] = grad_.rowwise().sum();
    norm2 += g_w_[l].squaredNorm() + g_b_[l].squaredNorm();
    if (l > 0) {
      grad_prev_.noalias() = online_.layers()[l].weights.transpose() * grad_;
      grad_ = (input.array() > 0.0F).select(grad_prev_, 0.0F);
    }
  }
  stats.grad_norm = std::sqrt(norm2);
  const double clip = config_.grad_clip_norm > 0.0 && stats.grad_norm > config_.grad_clip_norm
                          ? config_.grad_clip_norm / stats.grad_norm
                          : 1.0;
  apply_adam(clip);
  ++updates_;

  if (config_.target_update == TargetUpdate::kPeriod) {
    if (updates_ % config_.target_period == 0) {
      target_ = online_;
    }
  } else {
    const auto tau = static_cast<float>(config_.polyak_tau);
    for (std::size_t l = 0; l < layers; ++l) {
      DenseLayer& t = target_.layer(l);
      const DenseLayer& o = online_.layers()[l];
      t.weights = (1.0F - tau) * t.weights + tau * o.weights;
      t.bias = (1.0F - tau) * t.bias + tau * o.bias;
    }
  }
  return stats;
}

void QLearner::apply_adam(double clip_scale) {
  const double t = static_cast<double>(updates_ + 1);
  const auto b1 = static_cast<float>(config_.adam_beta1);
  const auto b2 = static_cast<float>(config_.adam_beta2);
  // Bias corrections folded into the step size and epsilon, as PyTorch's Adam does.
  const double c1 = 1.0 - std::pow(config_.adam_beta1, t);
  const double c2 = 1.0 - std::pow(config_.adam_beta2, t);
  const auto step = static_cast<float>(config_.learning_rate / c1);
  const auto sqrt_c2 = static_cast<float>(std::sqrt(c2));
  const auto eps = static_cast<float>(config_.adam_epsilon);
  const auto clip = static_cast<float>(clip_scale);
  auto adam = [&](auto& param, auto& m, auto& v, const auto& g) {
    m.array() = b1 * m.array() + (1.0F - b1) * clip * g.array();
    v.array() = b2 * v.array() + (1.0F - b2) * (clip * g.array()).square();
    param.array() -= step * m.array() / (v.array().sqrt() / sqrt_c2 + eps);
  };
  for (std::size_t l = 0; l < online_.num_layers(); ++l) {
    DenseLayer& layer = online_.layer(l);
    adam(layer.weights, m_w_[l], v_w_[l], g_w_[l]);
    adam(layer.bias, m_b_[l], v_b_[l], g_b_[l]);
  }
}

QLearner::State QLearner::state() const {
  return {online_, target_, m_w_, v_w_, m_b_, v_b_, updates_};
}

void QLearner::restore(State s) {
  if (s.online.num_layers() != online_.num_layers() || s.m_w.size() != m_w_.size()) {
    throw std::invalid_argument("checkpoint network shape differs from the config's");
  }
  for (std::size_t l = 0; l < online_.num_layers(); ++l) {
    const auto& w = online_.layers()[l].weights;
    if (s.online.layers()[l].weights.rows() != w.rows() ||
        s.online.layers()[l].weights.cols() != w.cols()) {
      throw std::invalid_argument("checkpoint layer " + std::to_string(l) +
                                  " shape differs from the config's");
    }
  }
  online_ = std::move(s.online);
  target_ = std::move(s.target);
  m_w_ = std::move(s.m_w);
  v_w_ = std::move(s.v_w);
  m_b_ = std::move(s.m_b);
  v_b_ = std::move(s.v_b);
  updates_ = s.updates;
}

}  // namespace acas::offline
