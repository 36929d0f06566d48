// Post-training quantization: the fixed-point encoding and the properties of the int8 model on
// small random networks.
#include "offline/quantize/quantize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#if defined(_OPENMP)
#include <omp.h>
#endif

#include "offline/quantize/compare.h"
#include "offline/quantize/fixed_point.h"
#include "runtime/core/mlp/engine.h"

namespace acas::offline {
namespace {

TEST(EncodeMultiplier, RepresentsTheFactor) {
  for (double m : {1e-9, 3.7e-6, 0.000123, 0.01, 0.4999999, 0.5, 0.75, 1.0, 3.0, 1000.0, 1e8}) {
    SCOPED_TRACE(m);
    const FixedMultiplier f = encode_multiplier(m);
    EXPECT_GE(f.multiplier, 1 << 30);
    EXPECT_LE(static_cast<std::int64_t>(f.multiplier), (std::int64_t{1} << 31) - 1);
    EXPECT_GE(f.shift, mlp::kMinShift);
    EXPECT_LE(f.shift, mlp::kMaxShift);
    EXPECT_NEAR(decode_multiplier(f) / m, 1.0, 1e-9);
  }
}

TEST(EncodeMultiplier, RoundingUpToTheNextPowerOfTwo) {
  const FixedMultiplier f = encode_multiplier(std::nextafter(1.0, 0.0));
  EXPECT_EQ(f.multiplier, 1 << 30);
  EXPECT_EQ(f.shift, 30);
}

TEST(EncodeMultiplier, DeadAndInvalidFactors) {
  EXPECT_EQ(encode_multiplier(0.0).multiplier, 0);
  EXPECT_EQ(encode_multiplier(0.0).shift, mlp::kMinShift);
  EXPECT_EQ(encode_multiplier(1e-12).multiplier, 0);  // below 2^-32: every output rounds to 0
  EXPECT_NE(encode_multiplier(std::ldexp(1.0, -32)).multiplier, 0);
  EXPECT_THROW(encode_multiplier(-1.0), std::invalid_argument);
  EXPECT_THROW(encode_multiplier(std::nan("")), std::invalid_argument);
  EXPECT_THROW(encode_multiplier(std::ldexp(1.0, 31)), std::invalid_argument);
}

FloatMlp small_net(std::uint64_t seed = 5) {
  FloatMlp m = FloatMlp::random({6, 16, 12, 4}, seed, mlp::OutputRule::kArgMax);
  auto layers = m.layers();
  for (auto& l : layers)
    l.bias = Eigen::VectorXf::Random(l.bias.size()) * 0.3F;
  InputNormalization norm{Eigen::VectorXf::Constant(6, -2), Eigen::VectorXf::Constant(6, 4),
                          Eigen::VectorXf::Constant(6, 1), Eigen::VectorXf::Constant(6, 3)};
  OutputAffine affine{Eigen::VectorXf::LinSpaced(4, 1, 2), Eigen::VectorXf::LinSpaced(4, -1, 1)};
  return FloatMlp(layers, norm, affine, mlp::OutputRule::kArgMax, 3);
}

TEST(Quantize, PerChannelSymmetricWeights) {
  const FloatMlp m = small_net();
  const Eigen::MatrixXf cal = random_inputs(m.input(), 2000, 1);
  QuantizeDiagnostics diag;
  QuantizeOptions nearest;  // the textbook scheme, checkable weight by weight
  nearest.weight_rounding = WeightRounding::kNearest;
  nearest.activation = ActivationCalibration::kMax;
  nearest.channel_equalization = 0.0;
  const QuantizedModel q = quantize(m, cal, nearest, &diag);
  ASSERT_EQ(q.layers.size(), m.num_layers());
  EXPECT_EQ(q.rule, mlp::OutputRule::kArgMax);
  EXPECT_EQ(q.observation_version, 3);
  for (std::size_t l = 0; l < q.layers.size(); ++l) {
    const QuantizedLayer& ql = q.layers[l];
    const Eigen::MatrixXf& w = m.layers()[l].weights;
    ASSERT_EQ(ql.weights.size(), static_cast<std::size_t>(w.size()));
    for (Eigen::Index o = 0; o < w.rows(); ++o) {
      // Per-tensor activation scales: the channel scale is s_w[o] * s_in.
      const double s_in = diag.layers[l].input_scale[0];
      EXPECT_EQ(diag.layers[l].input_scale.maxCoeff(), diag.layers[l].input_scale.minCoeff());
      const double t = diag.layers[l].channel_scale[static_cast<std::size_t>(o)];
      const double s_w = t / s_in;
      EXPECT_NEAR(s_w, w.row(o).cwiseAbs().maxCoeff() / 127.0, 1e-12 * s_w);
      int max_abs = 0;
      for (Eigen::Index i = 0; i < w.cols(); ++i) {
        const int wq = ql.weights[static_cast<std::size_t>(o * w.cols() + i)];
        EXPECT_GE(wq, -127);
        EXPECT_LE(wq, 127);
        EXPECT_EQ(wq, static_cast<int>(std::round(w(o, i) * s_in / t)));
        max_abs = std::max(max_abs, std::abs(wq));
      }
      EXPECT_EQ(max_abs, 127) << "each channel uses the full range";
      EXPECT_EQ(ql.bias[static_cast<std::size_t>(o)],
                static_cast<std::int32_t>(std::round(m.layers()[l].bias[o] / t)));
      if (l + 1 < q.layers.size()) {
        const double m_real = t / diag.layers[l].output_scale[o];
        const FixedMultiplier f{ql.multiplier[static_cast<std::size_t>(o)],
                                ql.shift[static_cast<std::size_t>(o)]};
        EXPECT_NEAR(decode_multiplier(f) / m_real, 1.0, 1e-9);
      } else {
        EXPECT_FLOAT_EQ(ql.out_scale[static_cast<std::size_t>(o)],
                        static_cast<float>(t * m.output().scale[o]));
        EXPECT_EQ(ql.out_offset[static_cast<std::size_t>(o)], m.output().offset[o]);
      }
    }
  }
  EXPECT_EQ(diag.clamped_biases, 0U);
  EXPECT_EQ(mlp::validate(q.view()), mlp::EngineStatus::kOk);
}

TEST(Quantize, ActivationScalesFromCalibration) {
  const FloatMlp m = small_net();
  const Eigen::MatrixXf cal = random_inputs(m.input(), 2000, 2);
  const auto tensors = m.forward_layers(cal);
  QuantizeDiagnostics diag;
  QuantizeOptions max;
  max.activation = ActivationCalibration::kMax;
  max.channel_equalization = 0.0;
  const QuantizedModel q = quantize(m, cal, max, &diag);
  EXPECT_FLOAT_EQ(q.input_scale, tensors[0].cwiseAbs().maxCoeff() / 127.0F);
  EXPECT_NEAR(diag.layers[1].input_scale[0], tensors[1].maxCoeff() / 255.0, 1e-12);
  EXPECT_EQ(diag.layers[0].output_scale, diag.layers[1].input_scale);
  EXPECT_EQ(diag.layers[0].saturated_fraction, 0.0);

  QuantizeOptions per_channel = max;  // each channel's own max maps to 255
  per_channel.channel_equalization = 1.0;
  QuantizeDiagnostics cdiag;
  quantize(m, cal, per_channel, &cdiag);
  for (Eigen::Index o = 0; o < tensors[1].rows(); ++o) {
    const double channel_max = tensors[1].row(o).maxCoeff();
    if (channel_max > 0) {
      EXPECT_NEAR(cdiag.layers[0].output_scale[o], channel_max / 255.0, 1e-12);
    }
  }
  EXPECT_EQ(cdiag.layers[0].saturated_fraction, 0.0);

  QuantizeOptions pct = max;
  pct.activation = ActivationCalibration::kPercentile;
  pct.percentile = 99.0;
  QuantizeDiagnostics pdiag;
  quantize(m, cal, pct, &pdiag);
  EXPECT_LT(pdiag.layers[0].calibration_value, pdiag.layers[0].calibration_max);
  EXPECT_GT(pdiag.layers[0].saturated_fraction, 0.0);
  EXPECT_LT(pdiag.layers[0].saturated_fraction, 0.01);
}

TEST(Quantize, BiasBeyondTwoToTheTwentyFour) {
  FloatMlp base = small_net();
  auto layers = base.layers();
  layers[1].weights.row(3) *= 1e-6F;  // tiny weights, so the bias needs a huge number of steps
  layers[1].bias[3] = 5.0F;
  const FloatMlp m(layers, base.input(), base.output(), base.rule(), 0);
  const Eigen::MatrixXf cal = random_inputs(m.input(), 500, 3);

  QuantizeOptions clamp;
  clamp.bias_overflow = BiasOverflow::kClamp;
  QuantizeDiagnostics diag;
  const QuantizedModel clamped = quantize(m, cal, clamp, &diag);
  EXPECT_EQ(diag.clamped_biases, 1U);
  EXPECT_EQ(diag.layers[1].clamped_biases, 1U);
  EXPECT_EQ(clamped.layers[1].bias[3], mlp::kMaxAbsBias);
  EXPECT_EQ(mlp::validate(clamped.view()), mlp::EngineStatus::kOk);

  QuantizeDiagnostics wdiag;
  const QuantizedModel widened = quantize(m, cal, {}, &wdiag);
  EXPECT_EQ(wdiag.clamped_biases, 0U);
  EXPECT_EQ(wdiag.widened_channels, 1U);
  EXPECT_LE(std::abs(widened.layers[1].bias[3]), mlp::kMaxAbsBias);
  const double s = wdiag.layers[1].channel_scale[3];
  EXPECT_NEAR(widened.layers[1].bias[3] * s, 5.0, 1e-5);  // the bias is kept, not clamped
  EXPECT_EQ(mlp::validate(widened.view()), mlp::EngineStatus::kOk);

  QuantizeOptions strict;
  strict.bias_overflow = BiasOverflow::kThrow;
  EXPECT_THROW(quantize(m, cal, strict), std::invalid_argument);
}

TEST(Quantize, RejectsWhatTheRuntimeCannotHold) {
  const FloatMlp wide = FloatMlp::random({4, 600, 2}, 1);
  EXPECT_THROW(quantize(wide, random_inputs(wide.input(), 10, 1)), std::invalid_argument);
  const FloatMlp deep = FloatMlp::random({4, 4, 4, 4, 4, 4, 4, 4, 4, 2}, 1);  // 9 layers
  EXPECT_THROW(quantize(deep, random_inputs(deep.input(), 10, 1)), std::invalid_argument);
  const FloatMlp m = small_net();
  EXPECT_THROW(quantize(m, Eigen::MatrixXf::Zero(5, 10)), std::invalid_argument);
  EXPECT_THROW(quantize(m, Eigen::MatrixXf::Zero(6, 0)), std::invalid_argument);
}

TEST(Quantize, Int8AgreesWithFloatOnASmallNetwork) {
  const FloatMlp m = small_net(9);
  const QuantizedModel q = quantize(m, random_inputs(m.input(), 5000, 10));
  const QuantizationReport r = compare(m, q, random_inputs(m.input(), 5000, 11));
  std::cout << "small random network: agreement " << r.agreement_rate << ", max |error| "
            << r.max_abs_error << ", mean |error| " << r.mean_abs_error << " (kernel " << r.kernel
            << ")\n";
  EXPECT_EQ(r.samples, 5000U);
  EXPECT_GE(r.agreement_rate, 0.95);
  EXPECT_GT(r.max_abs_error, 0.0);
  EXPECT_LE(r.mean_abs_error, r.max_abs_error);
  // Forcing the reference kernel gives the same numbers: all kernels are bit-exact.
  const QuantizationReport ref = compare(m, q, random_inputs(m.input(), 5000, 11), "reference");
  EXPECT_EQ(ref.max_abs_error, r.max_abs_error);
  EXPECT_EQ(ref.disagreements, r.disagreements);
  EXPECT_THROW(compare(m, q, random_inputs(m.input(), 10, 1), "no-such-kernel"),
               std::runtime_error);
}

// The weights and biases of every layer, in both precisions' storage.
bool same_network(const QuantizedModel& a, const QuantizedModel& b) {
  if (a.precision != b.precision || a.input_scale != b.input_scale ||
      a.layers.size() != b.layers.size()) {
    return false;
  }
  for (std::size_t l = 0; l < a.layers.size(); ++l) {
    const QuantizedLayer& x = a.layers[l];
    const QuantizedLayer& y = b.layers[l];
    if (x.weights != y.weights || x.weights16 != y.weights16 || x.bias != y.bias ||
        x.multiplier != y.multiplier || x.shift != y.shift || x.out_scale != y.out_scale) {
      return false;
    }
  }
  return true;
}

// The settings search screens every setting on part of a large calibration set and finishes the
// best few on all of it; a calibration set the screen's budget affords is searched exhaustively.
TEST(QuantizeSearch, ScreensALargeCalibrationSetAndFinishesTheBest) {
  const FloatMlp m = small_net(21);
  const Eigen::MatrixXf calibration = random_inputs(m.input(), 6000, 22);
  QuantizeOptions exhaustive;
  exhaustive.search = true;
  exhaustive.precision = PrecisionChoice::kInt8;
  QuantizeDiagnostics all;
  const QuantizedModel full = quantize(m, calibration, exhaustive, &all);
  EXPECT_EQ(all.candidates, 24U);  // the int8 grid, no screen: 6,000 columns are affordable

  QuantizeOptions screened = exhaustive;
  // 1,024 columns (the floor) of this network's 6,000 are screened.
  screened.screen_mac_budget = 1.0;
  screened.search_finalists = 3;
  QuantizeDiagnostics d;
  const QuantizedModel q = quantize(m, calibration, screened, &d);
  EXPECT_EQ(d.candidates, 24U + 3U);
  // The finalists are quantized on the whole set: the winner is a grid setting run as the
  // exhaustive search would run it, and it is at most as good as the exhaustive search's.
  QuantizeOptions winner = d.chosen;
  winner.search = false;
  QuantizeDiagnostics alone;
  EXPECT_TRUE(same_network(q, quantize(m, calibration, winner, &alone)));
  EXPECT_LE(d.validation_agreement, all.validation_agreement);
  EXPECT_GT(d.validation_agreement, 0.9);

  // One finalist per setting: the screen decides nothing, the result is the exhaustive one.
  screened.search_finalists = 24;
  QuantizeDiagnostics every;
  EXPECT_TRUE(same_network(full, quantize(m, calibration, screened, &every)));
  EXPECT_EQ(every.candidates, 24U);
}

// The candidates run on OpenMP's threads; the network chosen does not depend on how many.
TEST(QuantizeSearch, TheSameNetworkOnOneThreadAsOnSeveral) {
  const FloatMlp m = small_net(23);
  const Eigen::MatrixXf calibration = random_inputs(m.input(), 3000, 24);
  QuantizeOptions options;
  options.search = true;
  options.precision = PrecisionChoice::kAuto;
  const QuantizedModel threaded = quantize(m, calibration, options);
#if defined(_OPENMP)
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const QuantizedModel single = quantize(m, calibration, options);
  omp_set_num_threads(threads);
  EXPECT_TRUE(same_network(threaded, single));
#else
  EXPECT_TRUE(same_network(threaded, quantize(m, calibration, options)));
#endif
}

TEST(RandomInputs, InRangeAndSeeded) {
  const FloatMlp m = small_net();
  const Eigen::MatrixXf a = random_inputs(m.input(), 1000, 77);
  EXPECT_EQ(a.rows(), 6);
  EXPECT_EQ(a.cols(), 1000);
  EXPECT_GE(a.minCoeff(), -2.0F);
  EXPECT_LE(a.maxCoeff(), 4.0F);
  EXPECT_EQ(a, random_inputs(m.input(), 1000, 77));
  EXPECT_NE(a, random_inputs(m.input(), 1000, 78));
}

}  // namespace
}  // namespace acas::offline
