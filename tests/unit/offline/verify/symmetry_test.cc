#include "offline/verify/symmetry.h"

#include <gtest/gtest.h>

#include "runtime/core/advisory/actions.h"

namespace acas::offline::verify {
namespace {

constexpr Eigen::Index kObservation = obs::kFeatureCount;
constexpr Eigen::Index kClearLeft =
    advisory::combine(advisory::Vertical::kClear, advisory::Horizontal::kLeft);
constexpr Eigen::Index kClearRight =
    advisory::combine(advisory::Vertical::kClear, advisory::Horizontal::kRight);

// CLEAR-LEFT scores relu(sin_bearing), CLEAR-RIGHT right_weight relu(-sin_bearing), COC 0.5,
// the rest -1: an intruder well to the right gives LEFT. Symmetric when right_weight is 1.
FloatMlp turn_away(float right_weight) {
  DenseLayer hidden{Eigen::MatrixXf::Zero(2, kObservation), Eigen::VectorXf::Zero(2)};
  hidden.weights(0, obs::kSinBearing) = 1.0F;
  hidden.weights(1, obs::kSinBearing) = -1.0F;
  DenseLayer out{Eigen::MatrixXf::Zero(advisory::kActionCount, 2),
                 Eigen::VectorXf::Constant(advisory::kActionCount, -1.0F)};
  out.weights(kClearLeft, 0) = 1.0F;
  out.bias(kClearLeft) = 0.0F;
  out.weights(kClearRight, 1) = right_weight;
  out.bias(kClearRight) = 0.0F;
  out.bias(advisory::kClearOfConflict) = 0.5F;
  const InputNormalization n{Eigen::VectorXf::Constant(kObservation, -1.0e7F),
                             Eigen::VectorXf::Constant(kObservation, 1.0e7F),
                             Eigen::VectorXf::Zero(kObservation),
                             Eigen::VectorXf::Ones(kObservation)};
  return FloatMlp({hidden, out}, n,
                  {Eigen::VectorXf::Ones(advisory::kActionCount),
                   Eigen::VectorXf::Zero(advisory::kActionCount)},
                  mlp::OutputRule::kArgMax, obs::kObservationVersion);
}

// The ownship north at 300 ft/s, the intruder 1,000 - 2,000 ft ahead and east_lo - east_hi ft
// to the right, flying north.
std::vector<Box> ahead_right(double east_lo, double east_hi) {
  const Eigen::VectorXd lo =
      (Eigen::VectorXd(kStateCount) << 290, -5, 0, 1000, east_lo, -100, 300, -5, 0).finished();
  const Eigen::VectorXd hi =
      (Eigen::VectorXd(kStateCount) << 310, 5, 0, 2000, east_hi, 100, 300, 5, 0).finished();
  return {{lo, hi}};
}

TEST(Symmetry, TheMirrorNegatesTheEastAndSwapsTheHorizontalSense) {
  const State s = {300, 10, 1, 2000, 500, 100, -250, 40, -3};
  const advisory::AdvisoryState a(kClearLeft, 5, 1, -1);
  const auto o = observe(s, a);
  const auto m = observe(mirror(s), mirror(a));
  for (Eigen::Index i = 0; i < kObservation; ++i) {
    const bool negated =
        i == obs::kRelY || i == obs::kRelVy || i == obs::kSinBearing || i == obs::kSinRelHeading;
    const Eigen::Index j = i == obs::kPrevLeft    ? Eigen::Index{obs::kPrevRight}
                           : i == obs::kPrevRight ? Eigen::Index{obs::kPrevLeft}
                                                  : i;
    EXPECT_EQ(m[i], negated ? -o[j] : o[j]) << obs::kFeatureSpecs[i].name;
  }
  EXPECT_EQ(mirror_action(kClearLeft), kClearRight);
  EXPECT_EQ(mirror_action(advisory::kClearOfConflict), advisory::kClearOfConflict);
}

// The pair network's second half is the model at the mirrored observation.
TEST(Symmetry, ThePairEvaluatesTheModelAtTheMirror) {
  const FloatMlp model = turn_away(0.7F);
  const FloatMlp pair = mirrored_pair(model);
  const State s = {300, 0, 0, 1500, 2000, 0, 300, 0, 0};
  const auto o = observe(s, {});
  const auto m = observe(mirror(s), {});
  const Eigen::VectorXf y =
      pair.forward_one(Eigen::Map<const Eigen::VectorXf>(o.data(), kObservation));
  EXPECT_EQ(y.head(advisory::kActionCount),
            model.forward_one(Eigen::Map<const Eigen::VectorXf>(o.data(), kObservation)));
  EXPECT_EQ(y.tail(advisory::kActionCount),
            model.forward_one(Eigen::Map<const Eigen::VectorXf>(m.data(), kObservation)));
}

// Symmetric by construction: where one advisory wins throughout (sin_bearing 0.6 - 0.95, LEFT)
// the symmetry holds. Across the LEFT / COC boundary the bounds cannot refute a tie, so unknown
// is allowed there; a violated is only right at an exact float tie, where argmax's first index
// (LEFT before COC, COC before RIGHT) breaks the mirror: the search, which descends toward the
// unsafe set, finds one.
TEST(Symmetry, HoldsForASymmetricNetwork) {
  const FloatMlp model = turn_away(1.0F);
  const StateVerifyResult r = verify_symmetry(model, ahead_right(1600, 3000), {}, {20.0, 1});
  EXPECT_EQ(r.result.verdict, Verdict::kHolds) << r.result.reason;
  const StateVerifyResult across = verify_symmetry(model, ahead_right(0, 3000), {}, {2.0, 1});
  if (across.result.verdict == Verdict::kViolated) {
    const Eigen::VectorXf& y = across.result.outputs;
    EXPECT_EQ(y(kClearLeft), y(advisory::kClearOfConflict)) << "a violation away from a tie";
    EXPECT_EQ(y(advisory::kActionCount + kClearRight),
              y(advisory::kActionCount + advisory::kClearOfConflict));
  }
}

// CLEAR-RIGHT scored at 0.5 relu(-sin_bearing): at the mirror COC wins instead.
TEST(Symmetry, ViolatedForAnAsymmetricNetwork) {
  const FloatMlp model = turn_away(0.5F);
  const StateVerifyResult r = verify_symmetry(model, ahead_right(1600, 3000), {}, {20.0, 1});
  ASSERT_EQ(r.result.verdict, Verdict::kViolated) << r.result.reason;
  State s{};
  for (std::size_t i = 0; i < kStateCount; ++i) {
    s[i] = r.result.counterexample(static_cast<Eigen::Index>(i));
  }
  const auto o = observe(s, {});
  const auto m = observe(mirror(s), {});
  EXPECT_EQ(
      model.select(model.forward_one(Eigen::Map<const Eigen::VectorXf>(o.data(), kObservation))),
      kClearLeft);
  EXPECT_EQ(
      model.select(model.forward_one(Eigen::Map<const Eigen::VectorXf>(m.data(), kObservation))),
      advisory::kClearOfConflict);
}

// The random states tried before the branch and bound find it before any box is bounded.
TEST(Symmetry, TheSamplesFindACounterexampleFirst) {
  const StateVerifyResult r =
      verify_symmetry(turn_away(0.5F), ahead_right(1600, 3000), {}, {20.0, 1}, 100);
  ASSERT_EQ(r.result.verdict, Verdict::kViolated) << r.result.reason;
  EXPECT_EQ(r.result.boxes, 0U);
}

TEST(Symmetry, RefusesANormalisationThatIsNotSymmetric) {
  FloatMlp model = turn_away(1.0F);
  InputNormalization n = model.input();
  n.mean(obs::kSinBearing) = 0.1F;
  const FloatMlp shifted(model.layers(), n, model.output(), model.rule(),
                         model.observation_version());
  EXPECT_THROW(mirrored_pair(shifted), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::verify
