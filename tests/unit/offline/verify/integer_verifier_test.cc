#include "offline/verify/integer_verifier.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <limits>
#include <vector>

#include "runtime/core/mlp/dispatch.h"
#include "runtime/core/mlp/engine.h"
#include "tools/harness/random_network.h"

namespace acas::offline::verify {
namespace {

// A network of the engine, armed on the fastest kernel here.
struct Armed {
  explicit Armed(offline::QuantizedModel m) : model(std::move(m)), view(model.view()) {
    const mlp::KernelOps* ops = nullptr;
    EXPECT_EQ(mlp::select_kernel("", mlp::detect_cpu_features(), &ops), mlp::DispatchStatus::kOk);
    arena.resize(mlp::arena_bytes_needed(view, *ops));
    EXPECT_EQ(engine.init(view, *ops, arena), mlp::EngineStatus::kOk);
  }
  offline::QuantizedModel model;
  mlp::ModelView view;
  std::vector<std::byte> arena;
  mlp::Engine engine;
};

// unsafe: y0 - y1 >= threshold (strict: >), over [lo, hi] of both normalised inputs.
Property difference_property(double lo0, double hi0, double lo1, double hi1, double threshold,
                             bool strict) {
  Property p;
  p.inputs = 2;
  p.outputs = 2;
  p.regions.push_back({Eigen::Vector2d(lo0, lo1), Eigen::Vector2d(hi0, hi1)});
  p.unsafe.push_back({{Eigen::Vector2d(-1.0, 1.0), -threshold, strict}});
  p.source = "test";
  return p;
}

// The largest y0 - y1 the engine gives over every quantized point of the box, by brute force:
// each point's input is its quantization step times the scale (the networks' inputs are
// normalised already: mean 0, range 1), checked to quantize back to the point.
double brute_force_maximum(Armed& a, int z0_lo, int z0_hi, int z1_lo, int z1_hi) {
  const mlp::InputView& in = a.view.input;
  const bool wide = a.view.precision == mlp::Precision::kInt16;
  double best = -std::numeric_limits<double>::infinity();
  for (int z0 = z0_lo; z0 <= z0_hi; ++z0) {
    for (int z1 = z1_lo; z1 <= z1_hi; ++z1) {
      const std::vector<float> x = {static_cast<float>(z0) * in.scale,
                                    static_cast<float>(z1) * in.scale};
      for (std::size_t i = 0; i < 2; ++i) {
        const int back =
            wide
                ? mlp::quantize_input16(x[i], in.lo[i], in.hi[i], in.mean[i], in.range[i], in.scale)
                : mlp::quantize_input(x[i], in.lo[i], in.hi[i], in.mean[i], in.range[i], in.scale);
        EXPECT_EQ(back, i == 0 ? z0 : z1);
      }
      std::vector<float> q(2);
      EXPECT_EQ(a.engine.infer(x, 1, q), mlp::EngineStatus::kOk);
      best = std::max(best, static_cast<double>(q[0]) - static_cast<double>(q[1]));
    }
  }
  return best;
}

// Over every point of a small quantized box, the verifier's answer is the brute force's: with
// the threshold at the maximum, `>=` is violated (at a point the engine confirms) and `>` holds.
// Exact, not approximate: the integer network is decided as the engine computes it.
// `holds_boxes`: the boxes the `holds` took.
void cross_check(Armed& a, int steps0, int steps1, std::size_t* holds_boxes = nullptr,
                 unsigned threads = 0) {
  const double s = a.view.input.scale;
  // The box [k - 0.4, k + steps + 0.4] steps: its quantized points are k .. k + steps.
  const int k0 = -steps0 / 3;
  const int k1 = steps1 / 5;
  const double lo0 = (k0 - 0.4) * s;
  const double hi0 = (k0 + steps0 + 0.4) * s;
  const double lo1 = (k1 - 0.4) * s;
  const double hi1 = (k1 + steps1 + 0.4) * s;
  const double top = brute_force_maximum(a, k0, k0 + steps0, k1, k1 + steps1);
  const IntegerUnits units;  // the engine's own units (the networks' mean is 0, range 1)
  const Property reachable = difference_property(lo0, hi0, lo1, hi1, top, false);
  const IntegerVerifyResult violated =
      verify_integer(a.view, a.engine, reachable, units, {0.0, threads});
  ASSERT_EQ(violated.result.verdict, Verdict::kViolated);
  std::vector<float> q(2);
  const std::vector<float> x(violated.physical_input.data(), violated.physical_input.data() + 2);
  ASSERT_EQ(a.engine.infer(x, 1, q), mlp::EngineStatus::kOk);
  EXPECT_EQ(static_cast<double>(q[0]) - static_cast<double>(q[1]), top);
  EXPECT_TRUE(in_region(reachable, violated.result.counterexample.cast<double>()));
  const Property beyond = difference_property(lo0, hi0, lo1, hi1, top, true);
  const IntegerVerifyResult holds = verify_integer(a.view, a.engine, beyond, units, {0.0, threads});
  EXPECT_EQ(holds.result.verdict, Verdict::kHolds) << holds.result.reason;
  if (holds_boxes != nullptr) {
    *holds_boxes = holds.result.boxes;
  }
}

TEST(IntegerVerifier, AgreesWithBruteForceOverEveryPointOfASmallBoxInt8) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Armed a(harness::random_network({2, 10, 10, 2}, seed));
    cross_check(a, 40, 30);
  }
}

TEST(IntegerVerifier, AgreesWithBruteForceOverEveryPointOfASmallBoxInt16) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Armed a(harness::random_network16({2, 10, 10, 2}, seed));
    cross_check(a, 40, 30);
  }
}

// Saturating networks pin rows at 0 and the top: the bounds' requantization of both ends must
// still contain every point.
TEST(IntegerVerifier, AgreesWithBruteForceOnSaturatingNetworks) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Armed a(harness::random_network({2, 8, 8, 2}, seed, harness::Values::kSaturating));
    cross_check(a, 30, 30);
  }
}

// Deeper networks over boxes of 360,000 points: the bounds substituted back through the
// requantizations prove the maximum in 223, 1,169 and 1,547 boxes (seeds 1-3), where the interval
// bounds of the first version took 109,369, 20,141 and 77,215. A regression of their strength
// fails here.
TEST(IntegerVerifier, BackSubstitutionDecidesWideBoxesInFewBoxes) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Armed a(harness::random_network16({2, 32, 32, 32, 32, 2}, seed));
    std::size_t boxes = 0;
    cross_check(a, 599, 599, &boxes);
    EXPECT_LE(boxes, 2000U) << "seed " << seed;
  }
}

// The boxes are shared among worker threads: on one, three or four the answers are the brute
// force's, and every witness is the engine's maximum.
TEST(IntegerVerifier, TheAnswerDoesNotDependOnTheThreadCount) {
  for (unsigned threads : {1U, 3U, 4U}) {
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      Armed a(harness::random_network16({2, 32, 32, 32, 2}, seed));
      cross_check(a, 399, 399, nullptr, threads);
    }
  }
}

TEST(IntegerVerifier, ARegionWithoutAFloatInputHolds) {
  Armed a(harness::random_network({2, 4, 2}, 3));
  const double x = 0.25;
  const double next = std::nextafter(static_cast<float>(x), 1.0F);
  // Strictly between two neighbouring floats: no input of the engine lies in it.
  const Property p = difference_property(x + (next - x) / 4, x + (next - x) / 2, 0.0, 0.1,
                                         -std::numeric_limits<double>::infinity(), false);
  EXPECT_EQ(verify_integer(a.view, a.engine, p, {}, {}).result.verdict, Verdict::kHolds);
}

TEST(IntegerVerifier, RefusesAPropertyOfAnotherShape) {
  Armed a(harness::random_network({3, 4, 2}, 3));
  const Property p = difference_property(0.0, 0.1, 0.0, 0.1, 0.0, false);
  EXPECT_THROW(verify_integer(a.view, a.engine, p, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::verify
