#include "offline/rl/environment_pool.h"

#include "offline/common/parallel.h"
#include "offline/rl/reward.h"

namespace acas::offline {

EnvironmentPool::EnvironmentPool(const TrainConfig& config, std::uint64_t encounter_stream,
                                 std::uint64_t explore_stream)
    : config_(config), encounters_(config), encounter_seed_(config.seed ^ encounter_stream) {
  envs_.reserve(config.environments);
  for (std::size_t e = 0; e < config.environments; ++e) {
    auto env = std::make_unique<Env>();
    env->explore = CounterRng(config.seed ^ explore_stream, e);
    envs_.push_back(std::move(env));
  }
}

void EnvironmentPool::start_episode(Env& env, std::uint64_t& next) {
  env.encounter = encounters_.draw_playable(encounter_seed_, next);
  env.run = std::make_unique<EncounterRun>(env.encounter, config_.dynamics);
  env.run->observe(env.obs);
}

void EnvironmentPool::start_all(std::uint64_t& next) {
  for (auto& env : envs_) {
    start_episode(*env, next);
  }
}

void EnvironmentPool::step(const FloatMlp& online, double epsilon, unsigned threads,
                           ReplayBuffer& replay, std::uint64_t& next,
                           const std::function<void(std::uint8_t)>& on_episode_end) {
  constexpr std::size_t kFeatures = obs::kFeatureCount;
  const std::size_t n = envs_.size();
  batch_obs_.resize(static_cast<Eigen::Index>(kFeatures), static_cast<Eigen::Index>(n));
  for (std::size_t e = 0; e < n; ++e) {
    batch_obs_.col(static_cast<Eigen::Index>(e)) =
        Eigen::Map<const Eigen::VectorXf>(envs_[e]->obs.data(), kFeatures);
  }
  const Eigen::MatrixXf q = online.forward(batch_obs_);
  std::vector<std::uint8_t> actions(n);
  std::vector<StepResult> results(n);
  std::vector<std::array<float, kFeatures>> next_obs(n);
  for (std::size_t e = 0; e < n; ++e) {
    Env& env = *envs_[e];
    if (env.explore.bernoulli(epsilon)) {
      actions[e] = static_cast<std::uint8_t>(env.explore.below(advisory::kActionCount));
    } else {
      actions[e] = static_cast<std::uint8_t>(online.select(q.col(static_cast<Eigen::Index>(e))));
    }
  }
  parallel_for(n, threads, [&](std::size_t begin, std::size_t end, unsigned) {
    for (std::size_t e = begin; e < end; ++e) {
      Env& env = *envs_[e];
      results[e] = env.run->step(actions[e]);
      if (results[e].done) {
        next_obs[e].fill(0.0F);  // never bootstrapped from
      } else {
        env.run->observe(next_obs[e]);
      }
    }
  });
  // Replay order and encounter ids follow the environment index: independent of threads.
  for (std::size_t e = 0; e < n; ++e) {
    Env& env = *envs_[e];
    const auto reward =
        static_cast<float>(step_reward(config_.reward, results[e], env.run->state().advisory));
    replay.push(env.obs, actions[e], reward, next_obs[e], results[e].done);
    if (results[e].done) {
      const RunState& s = env.run->state();
      on_episode_end(
          static_cast<std::uint8_t>((s.nmac ? 1 : 0) | (s.alerted ? 2 : 0) | (s.reversed ? 4 : 0)));
      start_episode(env, next);
    } else {
      env.obs = next_obs[e];
    }
  }
}

}  // namespace acas::offline
