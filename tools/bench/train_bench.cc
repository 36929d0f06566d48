// Training throughput of the double-DQN learner (offline/rl/q_learner.h) on the paper's network,
// 25 -> 7 x 512 -> 9, batch 256: one `train/update` iteration is one whole QLearner::update
// (online forward on [s | s'], target forward on s', backward, clipping, Adam, target update).
// items_per_second = updates per second, in wall time (the products run on Eigen's OpenMP
// threads, so CPU time would count both cores). The arguments are Eigen's thread count and the
// products' precision (0 fp32, 1 bf16 operands with fp32 sums: LearnerConfig::precision).
//
// tools/bench/train_vs_torch.sh runs this beside tools/bench/torch_dqn_bench.py (the same update
// in PyTorch) and prints the ratio.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstdint>
#include <cstdio>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "offline/model/float_model_file.h"
#include "offline/rl/q_learner.h"
#include "offline/rl/train_config.h"
#include "offline/rl/trainer.h"
#include "runtime/core/advisory/actions.h"
#include "runtime/core/obs/observation.h"

namespace {

using acas::offline::Minibatch;
using acas::offline::QLearner;

constexpr std::size_t kBatch = 256;
constexpr std::size_t kHiddenLayers = 7;
constexpr std::uint16_t kHiddenWidth = 512;
constexpr std::uint64_t kSeed = 20240611;

acas::offline::TrainConfig paper_config(std::int64_t bf16) {
  acas::offline::TrainConfig config;
  config.hidden = std::vector<std::uint16_t>(kHiddenLayers, kHiddenWidth);
  config.batch_size = kBatch;
  config.learner.precision =
      bf16 != 0 ? acas::offline::Precision::kBf16 : acas::offline::Precision::kFp32;
  return config;
}

// Observations uniform inside the normalisation ranges, so no input is clamped and every
// ReLU pattern is a plausible one; rewards and 2 % terminal transitions as in training.
Minibatch random_minibatch(std::size_t batch, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto n = static_cast<Eigen::Index>(batch);
  const auto features = static_cast<Eigen::Index>(acas::obs::kFeatureCount);
  Minibatch b;
  b.obs.resize(features, n);
  b.next_obs.resize(features, n);
  for (Eigen::Index f = 0; f < features; ++f) {
    const auto& spec = acas::obs::kFeatureSpecs[static_cast<std::size_t>(f)];
    std::uniform_real_distribution<float> value(spec.lo, spec.hi);
    for (Eigen::Index j = 0; j < n; ++j) {
      b.obs(f, j) = value(rng);
      b.next_obs(f, j) = value(rng);
    }
  }
  std::uniform_int_distribution<int> action(0, acas::advisory::kActionCount - 1);
  std::normal_distribution<float> reward(0.0F, 1.0F);
  std::bernoulli_distribution done(0.02);
  b.reward.resize(n);
  for (std::size_t j = 0; j < batch; ++j) {
    b.action.push_back(static_cast<std::uint8_t>(action(rng)));
    b.reward[static_cast<Eigen::Index>(j)] = reward(rng);
    b.done.push_back(done(rng) ? 1 : 0);
  }
  return b;
}

void bm_update(benchmark::State& state) {
  Eigen::setNbThreads(static_cast<int>(state.range(0)));
  const acas::offline::TrainConfig config = paper_config(state.range(1));
  QLearner learner(acas::offline::initial_network(config), config.learner);
  const Minibatch batch = random_minibatch(kBatch, kSeed);
  // The first updates size the scratch buffers; what is timed is the steady state.
  for (int i = 0; i < 3; ++i) {
    benchmark::DoNotOptimize(learner.update(batch));
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(learner.update(batch));
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["eigen_threads"] = static_cast<double>(Eigen::nbThreads());
  state.counters["bf16"] = static_cast<double>(state.range(1));
}

// CRC-32C of the online network after a few updates on distinct minibatches: a change to
// q_learner.cc that is meant to be a pure speed-up must leave it as it was (on the same machine),
// and the 1- and 2-thread values must agree.
std::string fingerprint(int threads, std::int64_t bf16) {
  Eigen::setNbThreads(threads);
  const acas::offline::TrainConfig config = paper_config(bf16);
  QLearner learner(acas::offline::initial_network(config), config.learner);
  for (std::uint64_t i = 0; i < 10; ++i) {
    learner.update(random_minibatch(kBatch, kSeed + 1 + i));
  }
  // The file ends in its own CRC-32C, which a CRC over the whole file would turn into a constant.
  const std::vector<std::byte> bytes = acas::offline::serialize_float_model(learner.online());
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08x",
                acas::offline::crc32c(std::span(bytes).first(bytes.size() - 4)));
  return hex;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("train/update", bm_update)
      ->ArgNames({"threads", "bf16"})
      ->ArgsProduct({{1, 2}, {0, 1}})
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::AddCustomContext("batch", std::to_string(kBatch));
  benchmark::AddCustomContext("network", "25 -> 7 x 512 -> 9");
  benchmark::AddCustomContext("eigen_simd", Eigen::SimdInstructionSetsInUse());
  benchmark::AddCustomContext(
      "bf16_kernel", acas::offline::gemm::kernel_name(acas::offline::gemm::built_kernel()));
  for (const std::int64_t bf16 : {0, 1}) {
    benchmark::AddCustomContext(
        bf16 != 0 ? "online_crc32c_after_10_updates_bf16" : "online_crc32c_after_10_updates_fp32",
        "1 thread " + fingerprint(1, bf16) + ", 2 threads " + fingerprint(2, bf16));
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
