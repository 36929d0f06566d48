#include "offline/verify/observation_bounds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace acas::offline::verify {
namespace {

const advisory::AdvisoryState kAfterCoc;

Box point_box(const State& s) {
  Box b{Eigen::VectorXd(kStateCount), Eigen::VectorXd(kStateCount)};
  for (std::size_t i = 0; i < kStateCount; ++i) {
    b.lo(static_cast<Eigen::Index>(i)) = s[i];
    b.hi(static_cast<Eigen::Index>(i)) = s[i];
  }
  return b;
}

// Every feature of the builder's observation of s lies in the bounds of `box`.
void expect_inside(const Box& box, const State& s, const advisory::AdvisoryState& a) {
  const Box f = observation_bounds(box, a);
  const auto o = observe(s, a);
  for (std::size_t i = 0; i < obs::kFeatureCount; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    ASSERT_TRUE(f.lo(k) <= o[i] && o[i] <= f.hi(k))
        << obs::kFeatureSpecs[i].name << " = " << o[i] << " outside [" << f.lo(k) << ", " << f.hi(k)
        << "]";
  }
}

// The soundness of the map: for random boxes of every scale (straddling zero speeds, zero
// range and the 1 ft/s thresholds among them) and random float states inside, ends included,
// the real observation lies in the computed feature box.
TEST(ObservationBounds, HoldTheBuildersObservationOfEveryStateOfTheBox) {
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double scale[kStateCount] = {400, 400, 40, 20000, 20000, 2000, 400, 400, 40};
  std::size_t samples = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Box box{Eigen::VectorXd(kStateCount), Eigen::VectorXd(kStateCount)};
    // Widths from a thousandth of the scale to all of it; some centres near zero.
    for (std::size_t i = 0; i < kStateCount; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      const double near_zero = trial % 5 == 0 ? 0.002 : 1.0;
      const double c = (2.0 * unit(rng) - 1.0) * scale[i] * near_zero;
      const double w = scale[i] * std::pow(10.0, -3.0 * unit(rng));
      box.lo(k) = c - 0.5 * w * unit(rng);
      box.hi(k) = c + 0.5 * w * unit(rng);
    }
    const advisory::AdvisoryState a(static_cast<std::uint8_t>(trial % 9),
                                    static_cast<std::uint16_t>(trial % 70), 0, 0);
    for (int n = 0; n < 8; ++n) {
      State s{};
      for (std::size_t i = 0; i < kStateCount; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        const double u = unit(rng);
        const double v = u < 0.15   ? box.lo(k)
                         : u > 0.85 ? box.hi(k)
                                    : box.lo(k) + unit(rng) * (box.hi(k) - box.lo(k));
        s[i] = static_cast<float>(v);
      }
      expect_inside(box, s, a);
      ++samples;
    }
  }
  EXPECT_EQ(samples, 24000U);
}

// tau: a head-on point gives the builder's value within a few ulps; a receding intruder clamps
// to 0, a crawl to the 120 s horizon, and a box across the 1 ft/s of relative motion holds both
// the computed time and the builder's 0.
TEST(ObservationBounds, TauAndItsClamps) {
  const State head_on = {300, 0, 0, 6000, 0, 0, -300, 0, 0};  // 6000 ft at 600 ft/s: 10 s
  const Box f = observation_bounds(point_box(head_on), kAfterCoc);
  EXPECT_LE(f.lo(obs::kTau), 10.0);
  EXPECT_GE(f.hi(obs::kTau), 10.0);
  EXPECT_LT(f.hi(obs::kTau) - f.lo(obs::kTau), 1e-5);
  EXPECT_LE(f.lo(obs::kHmd), 0.0);

  const Box receding = observation_bounds(point_box({300, 0, 0, 6000, 0, 0, 400, 0, 0}), kAfterCoc);
  EXPECT_EQ(receding.lo(obs::kTau), 0.0);
  EXPECT_EQ(receding.hi(obs::kTau), 0.0);
  EXPECT_NEAR(receding.hi(obs::kHmd), 6000.0, 1e-2);

  const Box crawl = observation_bounds(point_box({300, 0, 0, 60000, 0, 0, 290, 0, 0}), kAfterCoc);
  EXPECT_EQ(crawl.lo(obs::kTau), obs::kMaxTauS);  // 6000 s away, clamped to the horizon
  EXPECT_EQ(crawl.hi(obs::kTau), obs::kMaxTauS);

  State slow = {300, 0, 0, 6000, 0, 0, 299.5F, 0, 0};  // closing at 0.5 ft/s: tau 0
  Box across = point_box(slow);
  across.lo(6) = 298.0;  // up to 2 ft/s of closing: tau up to 3000 s, clamped to 120
  const Box t = observation_bounds(across, kAfterCoc);
  EXPECT_EQ(t.lo(obs::kTau), 0.0);
  EXPECT_EQ(t.hi(obs::kTau), obs::kMaxTauS);
  expect_inside(across, slow, kAfterCoc);
  slow[6] = 298.0F;
  expect_inside(across, slow, kAfterCoc);
}

// Bearings: straight to the right, sin 1 and cos 0; around range 0, where the builder switches
// to (0, 1), the bounds hold that switch.
TEST(ObservationBounds, BearingsAndTheirZeroRange) {
  const Box right = observation_bounds(point_box({300, 0, 0, 0, 5000, 0, 300, 0, 0}), kAfterCoc);
  EXPECT_LE(right.lo(obs::kSinBearing), 1.0);
  EXPECT_GE(right.hi(obs::kSinBearing), 1.0);
  EXPECT_GT(right.lo(obs::kSinBearing), 0.9999);
  EXPECT_LE(right.lo(obs::kCosBearing), 0.0);
  EXPECT_GE(right.hi(obs::kCosBearing), 0.0);

  Box around_zero = point_box({300, 0, 0, 0, 0, 0, 300, 0, 0});
  around_zero.lo(3) = -1.0;
  around_zero.hi(3) = 1.0;
  const Box z = observation_bounds(around_zero, kAfterCoc);
  EXPECT_LE(z.lo(obs::kCosBearing), -1.0);
  EXPECT_GE(z.hi(obs::kCosBearing), 1.0);
  expect_inside(around_zero, {300, 0, 0, 0, 0, 0, 300, 0, 0}, kAfterCoc);
  expect_inside(around_zero, {300, 0, 0, -1, 0, 0, 300, 0, 0}, kAfterCoc);
}

// The builder's 1 ft/s threshold of a direction (obs::kMinSpeedFtS): an ownship flying east at 0.99
// ft/s has the frame due north (the intruder 100 ft east is to the right), at 1.01 ft/s its own
// (the intruder is ahead); the bounds agree on both sides.
TEST(ObservationBounds, TheDirectionThresholdIsTheBuilders) {
  const State slow = {0, 0.99F, 0, 0, 100, 0, 0, 0, 0};
  const State moving = {0, 1.01F, 0, 0, 100, 0, 0, 0, 0};
  EXPECT_EQ(observe(slow, kAfterCoc)[obs::kRelY], 100.0F);
  EXPECT_EQ(observe(moving, kAfterCoc)[obs::kRelX], 100.0F);
  const Box fs = observation_bounds(point_box(slow), kAfterCoc);
  const Box fm = observation_bounds(point_box(moving), kAfterCoc);
  EXPECT_EQ(fs.lo(obs::kRelY), 100.0);
  EXPECT_EQ(fs.hi(obs::kRelY), 100.0);
  EXPECT_NEAR(fm.lo(obs::kRelX), 100.0, 1e-3);
  EXPECT_NEAR(fm.hi(obs::kRelY), 0.0, 1e-3);
}

// Float operations: an exact result is a point, an inexact one spans the float result.
TEST(ObservationBounds, IntervalOperationsRoundOutward) {
  const Interval third = Interval{1.0F, 1.0F} / Interval{3.0F, 3.0F};
  EXPECT_LE(third.lo, 1.0F / 3.0F);
  EXPECT_GE(third.hi, 1.0F / 3.0F);
  EXPECT_LT(third.lo, third.hi);
  const Interval exact = Interval{1.5F, 1.5F} * Interval{2.0F, 2.0F};
  EXPECT_EQ(exact.lo, 3.0F);
  EXPECT_EQ(exact.hi, 3.0F);
  const float big = 1.0e8F;
  const Interval s = Interval{big, big} + Interval{1.0F, 1.0F};  // 1e8 + 1 is no float
  EXPECT_LE(s.lo, big + 1.0F);
  EXPECT_GE(s.hi, big + 1.0F);
  EXPECT_EQ(square(Interval{-2.0F, 3.0F}).lo, 0.0F);
  const Interval inf = Interval{1.0F, 1.0F} / Interval{-1.0F, 1.0F};
  EXPECT_EQ(inf.lo, -std::numeric_limits<float>::infinity());
}

TEST(ObservationBounds, RefuseABoxBeyondTheBuildersRange) {
  Box b = point_box({300, 0, 0, 6000, 0, 0, -300, 0, 0});
  b.hi(4) = 2.0e6;
  EXPECT_THROW(observation_bounds(b, kAfterCoc), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::verify
