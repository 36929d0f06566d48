// The learner fits the double-DQN target: terminal transitions regress Q(s, a) onto r, and a
// bootstrapped transition onto r + gamma * Q_target(s', argmax_a Q_online(s', a)).
#include "offline/rl/q_learner.h"

#include <gtest/gtest.h>

#include "offline/rl/trainer.h"

namespace acas::offline {
namespace {

Minibatch batch_of(const Eigen::MatrixXf& obs, std::uint8_t action, float reward, bool done) {
  Minibatch b;
  b.obs = obs;
  b.next_obs = obs;
  b.action.assign(static_cast<std::size_t>(obs.cols()), action);
  b.reward = Eigen::VectorXf::Constant(obs.cols(), reward);
  b.done.assign(static_cast<std::size_t>(obs.cols()), done ? 1 : 0);
  return b;
}

TEST(QLearner, TerminalTransitionsRegressOntoTheReward) {
  TrainConfig config;
  config.hidden = {32, 32};
  LearnerConfig lc;
  lc.learning_rate = 1e-3;
  QLearner learner(initial_network(config), lc);
  const Eigen::MatrixXf obs = Eigen::MatrixXf::Zero(25, 16);
  const Minibatch b = batch_of(obs, 3, -0.5F, true);
  double first = 0;
  double last = 0;
  for (int i = 0; i < 1500; ++i) {
    const UpdateStats s = learner.update(b);
    first = i == 0 ? s.loss : first;
    last = s.loss;
  }
  EXPECT_LT(last, first * 1e-3);
  EXPECT_NEAR(learner.online().forward(obs)(3, 0), -0.5F, 0.01F);
  EXPECT_EQ(learner.updates(), 1500U);
}

TEST(QLearner, BootstrapUsesTheTargetNetworkAndGamma) {
  TrainConfig config;
  config.hidden = {16};
  LearnerConfig lc;
  lc.learning_rate = 1e-3;
  lc.gamma = 0.5;
  lc.target_period = 1'000'000;  // the target network stays the initial one
  QLearner learner(initial_network(config), lc);
  const Eigen::MatrixXf obs = Eigen::MatrixXf::Zero(25, 8);
  const Eigen::VectorXf q0 = learner.target().forward(obs).col(0);
  for (int i = 0; i < 2000; ++i) {
    learner.update(batch_of(obs, 0, 1.0F, false));
  }
  // Q(s, 0) -> 1 + 0.5 * Q_target(s, a*), a* = argmax of the online net, which by now is 0.
  Eigen::Index best = 0;
  learner.online().forward(obs).col(0).maxCoeff(&best);
  EXPECT_NEAR(learner.online().forward(obs)(0, 0), 1.0F + 0.5F * q0[best], 0.02F);
}

TEST(QLearner, RefusesANonIdentityOutputAffine) {
  TrainConfig config;
  config.hidden = {8};
  const FloatMlp net = initial_network(config);
  OutputAffine affine = net.output();
  affine.scale[0] = 2.0F;
  const FloatMlp scaled(net.layers(), net.input(), affine, net.rule(), net.observation_version());
  EXPECT_THROW(QLearner(scaled, {}), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline
