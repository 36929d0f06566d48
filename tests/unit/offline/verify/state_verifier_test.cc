#include "offline/verify/state_verifier.h"

#include <gtest/gtest.h>

#include <cmath>

#include "offline/verify/float_verifier.h"

namespace acas::offline::verify {
namespace {

constexpr Eigen::Index kFeatures = obs::kFeatureCount;

// Inputs passed through unscaled, over a range wider than any feature of the tests.
InputNormalization identity() {
  return {Eigen::VectorXf::Constant(kFeatures, -1.0e7F),
          Eigen::VectorXf::Constant(kFeatures, 1.0e7F), Eigen::VectorXf::Zero(kFeatures),
          Eigen::VectorXf::Ones(kFeatures)};
}

// y0 = range - rel_x (never negative: range >= |rel_x|), y1 = 0, through ReLUs:
// relu(range) - relu(rel_x) + relu(-rel_x).
FloatMlp range_minus_ahead() {
  DenseLayer hidden{Eigen::MatrixXf::Zero(3, kFeatures), Eigen::VectorXf::Zero(3)};
  hidden.weights(0, obs::kRange) = 1.0F;
  hidden.weights(1, obs::kRelX) = 1.0F;
  hidden.weights(2, obs::kRelX) = -1.0F;
  DenseLayer out{Eigen::MatrixXf::Zero(2, 3), Eigen::VectorXf::Zero(2)};
  out.weights.row(0) << 1.0F, -1.0F, 1.0F;
  return FloatMlp({hidden, out}, identity(), {Eigen::VectorXf::Ones(2), Eigen::VectorXf::Zero(2)},
                  mlp::OutputRule::kArgMax, obs::kObservationVersion);
}

// The ownship north at 300 ft/s, the intruder 1,000 - 2,000 ft ahead and up to 1,000 ft aside,
// flying along.
StateProperty aside(const LinearConstraint& unsafe) {
  StateProperty p;
  const Eigen::VectorXd lo =
      (Eigen::VectorXd(kStateCount) << 300, 0, 0, 1000, -1000, 0, 300, 0, 0).finished();
  const Eigen::VectorXd hi =
      (Eigen::VectorXd(kStateCount) << 300, 0, 0, 2000, 1000, 0, 300, 0, 0).finished();
  p.regions.push_back({lo, hi});
  p.outputs = 2;
  p.unsafe = {{unsafe}};
  p.source = "test";
  return p;
}

// Over the states, range - rel_x >= 0 holds; over the box of their features, where range and
// rel_x vary independently, the float verifier finds the feature combination that violates it.
TEST(StateVerifier, HoldsOverStatesWhereTheFeatureBoxIsViolated) {
  const FloatMlp net = range_minus_ahead();
  const StateProperty p = aside({Eigen::Vector2d(1.0, 0.0), -1.0, false});  // y0 <= -1
  const StateVerifyResult r = verify_state(net, p, {10.0, 1});
  EXPECT_EQ(r.result.verdict, Verdict::kHolds) << r.result.reason;
  EXPECT_GT(r.result.boxes, 1U);

  Property features;
  features.inputs = kFeatures;
  features.outputs = 2;
  features.regions.push_back(observation_bounds(p.regions[0], p.advisory));
  features.unsafe = p.unsafe;
  features.source = "test features";
  const VerifyResult f = verify_float(net, to_network_units(features, net), {10.0, 1});
  EXPECT_EQ(f.verdict, Verdict::kViolated);
}

// The largest range - rel_x of the box is sqrt(2) 1000 - 1000 = 414.2 ft, at its corners: 400
// is reached, by a state the builder and the evaluator confirm; 420 is not.
TEST(StateVerifier, ViolatedWithAWitnessTheBuilderConfirms) {
  const FloatMlp net = range_minus_ahead();
  const StateProperty p = aside({Eigen::Vector2d(-1.0, 0.0), -400.0, false});  // y0 >= 400
  const StateVerifyResult r = verify_state(net, p, {10.0, 1});
  ASSERT_EQ(r.result.verdict, Verdict::kViolated) << r.result.reason;
  State s{};
  for (std::size_t i = 0; i < kStateCount; ++i) {
    s[i] = r.result.counterexample(static_cast<Eigen::Index>(i));
    EXPECT_GE(s[i], p.regions[0].lo(static_cast<Eigen::Index>(i)));
    EXPECT_LE(s[i], p.regions[0].hi(static_cast<Eigen::Index>(i)));
  }
  const auto o = observe(s, p.advisory);
  EXPECT_EQ(Eigen::Map<const Eigen::VectorXf>(o.data(), kFeatures), r.observation);
  const Eigen::VectorXf y = net.forward_one(r.observation);
  EXPECT_EQ(y, r.result.outputs);
  EXPECT_GE(y(0), 400.0F);
  EXPECT_NEAR(y(0), std::hypot(static_cast<double>(s[3]), static_cast<double>(s[4])) - s[3], 1e-2);

  const StateVerifyResult above =
      verify_state(net, aside({Eigen::Vector2d(-1.0, 0.0), -420.0, false}), {10.0, 1});
  EXPECT_EQ(above.result.verdict, Verdict::kHolds) << above.result.reason;
}

Property stated_state(double previous_lo, double previous_hi) {
  Property p;
  p.inputs = kStatePropertyInputs;
  p.outputs = 2;
  Eigen::VectorXd lo = Eigen::VectorXd::Zero(kStatePropertyInputs);
  Eigen::VectorXd hi = Eigen::VectorXd::Zero(kStatePropertyInputs);
  lo(9) = previous_lo;
  hi(9) = previous_hi;
  p.regions.push_back({lo, hi});
  p.unsafe = {{{Eigen::Vector2d(1.0, 0.0), 0.0, false}}};
  p.source = "p.vnnlib";
  return p;
}

TEST(StateVerifier, ReadsTheAdvisoryAndRefusesOneNotFixed) {
  const StateProperty p = to_state_property(stated_state(7, 7));
  EXPECT_EQ(p.advisory.previous_action(), 7);
  EXPECT_EQ(p.regions[0].lo.size(), static_cast<Eigen::Index>(kStateCount));
  EXPECT_THROW(to_state_property(stated_state(3, 4)), std::invalid_argument);
  EXPECT_THROW(to_state_property(stated_state(9, 9)), std::invalid_argument);
  EXPECT_THROW(to_state_property(stated_state(2.5, 2.5)), std::invalid_argument);
  Property wrong = stated_state(4, 4);
  wrong.inputs = 25;
  EXPECT_THROW(to_state_property(wrong), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::verify
