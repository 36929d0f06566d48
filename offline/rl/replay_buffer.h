// Fixed-capacity ring of transitions; the oldest is overwritten once full.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "offline/common/counter_rng.h"
#include "offline/rl/q_learner.h"

namespace acas::offline {

class ReplayBuffer {
 public:
  ReplayBuffer(std::size_t capacity, std::size_t features)
      : features_(features),
        obs_(features, static_cast<Eigen::Index>(capacity)),
        next_obs_(features, static_cast<Eigen::Index>(capacity)),
        action_(capacity),
        reward_(capacity),
        done_(capacity) {}

  void push(std::span<const float> obs, std::uint8_t action, float reward,
            std::span<const float> next_obs, bool done) {
    const auto i = static_cast<Eigen::Index>(head_);
    obs_.col(i) = Eigen::Map<const Eigen::VectorXf>(obs.data(), obs_.rows());
    next_obs_.col(i) = Eigen::Map<const Eigen::VectorXf>(next_obs.data(), next_obs_.rows());
    action_[head_] = action;
    reward_[head_] = reward;
    done_[head_] = done ? 1 : 0;
    head_ = (head_ + 1) % capacity();
    size_ = size_ < capacity() ? size_ + 1 : size_;
  }

  // Uniform sample with replacement into `batch` (sized here).
  void sample(std::size_t count, CounterRng& rng, Minibatch& batch) const {
    const auto n = static_cast<Eigen::Index>(count);
    batch.obs.resize(obs_.rows(), n);
    batch.next_obs.resize(obs_.rows(), n);
    batch.action.resize(count);
    batch.reward.resize(n);
    batch.done.resize(count);
    for (std::size_t j = 0; j < count; ++j) {
      const std::size_t i = rng.below(size_);
      const auto jj = static_cast<Eigen::Index>(j);
      batch.obs.col(jj) = obs_.col(static_cast<Eigen::Index>(i));
      batch.next_obs.col(jj) = next_obs_.col(static_cast<Eigen::Index>(i));
      batch.action[j] = action_[i];
      batch.reward[jj] = reward_[i];
      batch.done[j] = done_[i];
    }
  }

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return action_.size(); }
  std::size_t head() const { return head_; }
  std::size_t features() const { return features_; }

  // Raw storage for checkpoints.
  Eigen::MatrixXf& obs() { return obs_; }
  Eigen::MatrixXf& next_obs() { return next_obs_; }
  std::vector<std::uint8_t>& action() { return action_; }
  std::vector<float>& reward() { return reward_; }
  std::vector<std::uint8_t>& done() { return done_; }
  void set_cursor(std::size_t size, std::size_t head) {
    size_ = size;
    head_ = head;
  }

 private:
  std::size_t features_;
  Eigen::MatrixXf obs_, next_obs_;
  std::vector<std::uint8_t> action_;
  std::vector<float> reward_;
  std::vector<std::uint8_t> done_;
  std::size_t size_ = 0;
  std::size_t head_ = 0;
};

}  // namespace acas::offline
