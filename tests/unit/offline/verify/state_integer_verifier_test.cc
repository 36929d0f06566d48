// The state verifier on a blob's integer network (verify_state_integer) against sampled states:
// no sampled state contradicts a `holds`, every `violated` comes with a state that the real
// builder and the engine confirm, and the thresholds where the answer turns lie next to the
// sampled maximum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "offline/verify/state_verifier.h"
#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"
#include "tools/harness/random_network.h"

namespace acas::offline::verify {
namespace {

// A random network over the observation, its inputs normalised over each feature's range as a
// trained model's are, armed on the fastest kernel here.
struct ObservationBlob {
  explicit ObservationBlob(offline::QuantizedModel m) : model(std::move(m)) {
    for (std::size_t i = 0; i < obs::kFeatureCount; ++i) {
      const obs::FeatureSpec& f = obs::kFeatureSpecs[i];
      model.input_lo[i] = f.lo;
      model.input_hi[i] = f.hi;
      model.input_mean[i] = 0.5F * (f.lo + f.hi);
      model.input_range[i] = 0.5F * (f.hi - f.lo);
    }
    view = model.view();
    const mlp::KernelOps* ops = nullptr;
    EXPECT_EQ(mlp::select_kernel("", mlp::detect_cpu_features(), &ops), mlp::DispatchStatus::kOk);
    arena.resize(mlp::arena_bytes_needed(view, *ops));
    EXPECT_EQ(engine.init(view, *ops, arena), mlp::EngineStatus::kOk);
  }
  // y0 - y1 as the engine computes it at the builder's observation of s.
  double difference(const State& s, const advisory::AdvisoryState& a) {
    const auto o = observe(s, a);
    std::vector<float> q(2);
    EXPECT_EQ(engine.infer(o, 1, q), mlp::EngineStatus::kOk);
    return static_cast<double>(q[0]) - static_cast<double>(q[1]);
  }
  offline::QuantizedModel model;
  mlp::ModelView view;
  std::vector<std::byte> arena;
  mlp::Engine engine;
};

// The ownship north at 250 - 300 ft/s, the intruder 1,000 - 3,000 ft ahead, up to 500 ft aside,
// coming head-on at 250 - 300 ft/s; unsafe: y0 - y1 >= threshold.
StateProperty head_on(double threshold) {
  StateProperty p;
  p.regions.push_back(
      {(Eigen::VectorXd(kStateCount) << 250, 0, 0, 1000, -500, 0, -300, 0, 0).finished(),
       (Eigen::VectorXd(kStateCount) << 300, 0, 0, 3000, 500, 0, -250, 0, 0).finished()});
  p.outputs = 2;
  p.unsafe = {{{Eigen::Vector2d(-1.0, 1.0), -threshold, false}}};
  p.source = "test";
  return p;
}

bool inside(const Box& b, const Eigen::VectorXf& s) {
  return (s.cast<double>().array() >= b.lo.array()).all() &&
         (s.cast<double>().array() <= b.hi.array()).all();
}

// Sampled states' maximum m of y0 - y1; thresholds from below m (never holds) to above it, each
// given 2 s on one thread and on three: where decided, a `holds` lies above every sample and a
// `violated` comes with a state in the region that the builder and the engine confirm, and no
// `violated` lies above a `holds`. Counts the thresholds decided each way.
struct Decided {
  int holds = 0;
  int violated = 0;
};
void cross_check(ObservationBlob& blob, Decided& decided) {
  const StateProperty region = head_on(0.0);
  const Box& box = region.regions.front();
  std::mt19937_64 rng(17);
  double top = -std::numeric_limits<double>::infinity();
  double bottom = std::numeric_limits<double>::infinity();
  for (int n = 0; n < 3000; ++n) {
    State s{};
    for (std::size_t i = 0; i < kStateCount; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      s[i] = static_cast<float>(std::uniform_real_distribution<double>(box.lo(k), box.hi(k))(rng));
    }
    const double d = blob.difference(s, region.advisory);
    top = std::max(top, d);
    bottom = std::min(bottom, d);
  }
  const double step = 0.05 * (top - bottom);
  bool held = false;
  for (int k = -2; k <= 4; ++k) {
    const double threshold = top + k * step;
    const StateProperty p = head_on(threshold);
    const StateVerifyResult r = verify_state_integer(blob.view, blob.engine, p, {2.0, 1});
    // Shared among three threads, the same answer where both decide; a witness of its own.
    const StateVerifyResult shared = verify_state_integer(blob.view, blob.engine, p, {2.0, 3});
    if (shared.result.verdict != Verdict::kUnknown && r.result.verdict != Verdict::kUnknown) {
      EXPECT_EQ(shared.result.verdict, r.result.verdict) << "at " << threshold;
    }
    if (shared.result.verdict == Verdict::kViolated) {
      State s{};
      for (std::size_t i = 0; i < kStateCount; ++i) {
        s[i] = shared.result.counterexample(static_cast<Eigen::Index>(i));
      }
      EXPECT_TRUE(inside(box, shared.result.counterexample));
      EXPECT_GE(blob.difference(s, p.advisory), threshold);
    }
    if (r.result.verdict == Verdict::kHolds) {
      EXPECT_GT(threshold, top) << "a sampled state contradicts holds";
      held = true;
      ++decided.holds;
      continue;
    }
    if (r.result.verdict == Verdict::kUnknown) {
      continue;
    }
    ++decided.violated;
    EXPECT_FALSE(held) << "violated at " << threshold << ", above a threshold that held";
    ASSERT_EQ(r.result.counterexample.size(), static_cast<Eigen::Index>(kStateCount));
    EXPECT_TRUE(inside(box, r.result.counterexample));
    State s{};
    for (std::size_t i = 0; i < kStateCount; ++i) {
      s[i] = r.result.counterexample(static_cast<Eigen::Index>(i));
    }
    EXPECT_GE(blob.difference(s, p.advisory), threshold);
  }
}

// Here all 14 thresholds of two seeds are decided: 7 hold and 7 are violated (int8), 4 and 10
// (int16); the 2 s limits leave room for a loaded machine.
TEST(StateIntegerVerifier, AgreesWithSampledStatesInt8) {
  Decided decided;
  for (std::uint64_t seed = 2; seed <= 3; ++seed) {
    ObservationBlob blob(harness::random_network({25, 12, 12, 2}, seed));
    cross_check(blob, decided);
  }
  EXPECT_GE(decided.holds, 4);
  EXPECT_GE(decided.violated, 6);
}

TEST(StateIntegerVerifier, AgreesWithSampledStatesInt16) {
  Decided decided;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    ObservationBlob blob(harness::random_network16({25, 12, 12, 2}, seed));
    cross_check(blob, decided);
  }
  EXPECT_GE(decided.holds, 4);
  EXPECT_GE(decided.violated, 6);
}

TEST(StateIntegerVerifier, RefusesANetworkNotOverTheObservation) {
  ObservationBlob blob(harness::random_network({25, 8, 2}, 4));
  StateProperty p = head_on(0.0);
  p.outputs = 3;
  EXPECT_THROW(verify_state_integer(blob.view, blob.engine, p, {}), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::verify
