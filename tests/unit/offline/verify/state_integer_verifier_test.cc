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
#include "offline/verify/symmetry.h"
#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"
#include "tools/harness/random_network.h"

namespace acas::offline::verify {
namespace {

// A random network over the observation, its inputs normalised over each feature's range as a
// trained model's are (symmetric for the mirror's features), armed on the fastest kernel here.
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
  // The engine's outputs at the builder's observation of s.
  std::vector<float> outputs(const State& s, const advisory::AdvisoryState& a) {
    const auto o = observe(s, a);
    std::vector<float> q(model.output_dim());
    EXPECT_EQ(engine.infer(o, 1, q), mlp::EngineStatus::kOk);
    return q;
  }
  std::uint8_t advisory_at(const State& s, const advisory::AdvisoryState& a) {
    return static_cast<std::uint8_t>(mlp::select_output(outputs(s, a), view.rule));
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
    const StateVerifyResult r = verify_state_integer(blob.view, blob.engine, p, {60.0, 1});
    // Shared among three threads, the same answer where both decide; a witness of its own.
    const StateVerifyResult shared = verify_state_integer(blob.view, blob.engine, p, {60.0, 3});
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
// (int16), in about 0.1 s each on the dev build; the 60 s limits are for the sanitizer build on a
// loaded machine (20 - 30x slower), where 2 s left half of them unknown.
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

// The ownship north at 250 - 300 ft/s, an intruder 1,000 - 5,000 ft ahead, 200 - 2,000 ft to the
// right, on any heading within 100 ft/s of head-on.
std::vector<Box> right_of_track() {
  return {{(Eigen::VectorXd(kStateCount) << 250, 0, 0, 1000, 200, -50, -300, -100, 0).finished(),
           (Eigen::VectorXd(kStateCount) << 300, 0, 0, 5000, 2000, 50, -200, 100, 0).finished()}};
}

// The integer pair computes, bit for bit, the network at the observation and at the mirrored
// state's observation: the quantization of a negated feature is the negated quantization.
TEST(StateIntegerVerifier, TheIntegerPairIsTheNetworkAtBothStates) {
  for (const bool wide : {false, true}) {
    ObservationBlob blob(wide ? harness::random_network16({25, 12, 12, 9}, 5)
                              : harness::random_network({25, 12, 12, 9}, 5));
    ObservationBlob pair(mirrored_pair(blob.view));
    const advisory::AdvisoryState a(3, 4, 1, -1);  // CLEAR-LEFT for 4 s
    std::mt19937_64 rng(3);
    const std::vector<Box> region = right_of_track();
    const Box& box = region.front();
    for (int n = 0; n < 200; ++n) {
      State s{};
      for (std::size_t i = 0; i < kStateCount; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        s[i] =
            static_cast<float>(std::uniform_real_distribution<double>(box.lo(k), box.hi(k))(rng));
      }
      std::vector<float> both = blob.outputs(s, a);
      const std::vector<float> m = blob.outputs(mirror(s), mirror(a));
      both.insert(both.end(), m.begin(), m.end());
      EXPECT_EQ(pair.outputs(s, a), both);
    }
  }
}

// A random network is no mirror of itself: violated, with a state where the engine's advisory
// mirrored is not the mirrored state's. With COC's output raised far above the others it wins at
// both states everywhere, and the symmetry holds.
TEST(StateIntegerVerifier, DecidesTheMirrorOnTheIntegerNetwork) {
  ObservationBlob blob(harness::random_network({25, 12, 12, 9}, 6));
  const StateVerifyResult r =
      verify_symmetry_integer(blob.view, blob.engine, right_of_track(), {}, {10.0, 2});
  ASSERT_EQ(r.result.verdict, Verdict::kViolated) << r.result.reason;
  State s{};
  for (std::size_t i = 0; i < kStateCount; ++i) {
    s[i] = r.result.counterexample(static_cast<Eigen::Index>(i));
  }
  EXPECT_TRUE(inside(right_of_track().front(), r.result.counterexample));
  EXPECT_NE(blob.advisory_at(mirror(s), {}), mirror_action(blob.advisory_at(s, {})));

  offline::QuantizedModel coc = harness::random_network({25, 12, 12, 9}, 6);
  coc.layers.back().out_offset[advisory::kClearOfConflict] = 1.0e4F;
  ObservationBlob clear(std::move(coc));
  const StateVerifyResult holds =
      verify_symmetry_integer(clear.view, clear.engine, right_of_track(), {}, {10.0, 2});
  EXPECT_EQ(holds.result.verdict, Verdict::kHolds) << holds.result.reason;
}

TEST(StateIntegerVerifier, RefusesTheMirrorOfANormalisationThatIsNotSymmetric) {
  offline::QuantizedModel m = harness::random_network({25, 8, 9}, 7);
  ObservationBlob blob(std::move(m));
  blob.model.input_mean[obs::kRelY] = 10.0F;
  blob.view = blob.model.view();
  EXPECT_THROW(mirrored_pair(blob.view), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::verify
