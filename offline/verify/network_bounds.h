// Linear bounds of a ReLU network over a box of inputs by back-substitution (DeepPoly, CROWN):
// each hidden layer's pre-activations are bounded by substituting their linear form back
// through the relaxations of the layers below to the inputs, layer by layer; an unstable ReLU
// (range [l, u] across 0) is relaxed by its chord u (z - l) / (u - l) above and by z or 0 below,
// whichever keeps the smaller area. A constraint c . y is then bounded by substituting c itself
// back, with each relaxation taken on the side its coefficient's sign calls for, so that the
// outputs' correlations are kept.
//
// The arithmetic is double on the network's float32 weights (exact in double); every bound comes
// with a margin that covers its rounding, so that a bound less its margin is sound for the exact
// network (offline/verify/README.md, "Soundness"). The same substitution serves the integer
// network of a blob (integer_verifier.h): its layers are exact integer affine maps, and its
// activation, the requantization, is relaxed by the caller with intercepts on both sides.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/verify/property.h"

namespace acas::offline::verify {

// One linear function of the inputs per row: row . [x; 1].
using LinearFunctions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The relaxation of one hidden layer's activations over one box, per row:
// lower_slope z + lower_intercept <= h <= upper_slope z + upper_intercept, slopes >= 0.
struct LayerRelaxation {
  Eigen::VectorXd lower_slope, lower_intercept, upper_slope, upper_intercept;
};
struct Relaxation {
  std::vector<LayerRelaxation> layers;
};

// Relaxes hidden layer k's activations, given bounds l <= z <= u of its pre-activations over the
// box (margins included). Called for k = 0, 1, ... in order.
using Activation = std::function<LayerRelaxation(std::size_t k, const Eigen::VectorXd& l,
                                                 const Eigen::VectorXd& u)>;

// One affine layer z = weights h + bias, exact in double.
struct AffineLayer {
  Eigen::MatrixXd weights;
  Eigen::VectorXd bias;
};

// c_r . y >= functions.row(r) . [x; 1] - margin(r) at every input of the box.
struct LinearLowerBounds {
  LinearFunctions functions;
  Eigen::VectorXd margin;
  // Per row and input, the sum over the paths from that input of the products of the weights'
  // magnitudes and the relaxations' larger slopes: an estimate of how much the input can move
  // the row's value in the box (ReluVal's gradient interval, in magnitude, with the slopes for
  // the ReLUs' derivatives), where `functions`' slope may be small because the relaxations'
  // lower sides cut the paths. It guides the split; no bound rests on it.
  Eigen::MatrixXd influence;
};

class NetworkBounds {
 public:
  // The network from its normalised inputs to its raw outputs (before the output affine).
  explicit NetworkBounds(const FloatMlp& model);
  // Layers whose hidden activations the caller's Activation relaxes.
  explicit NetworkBounds(const std::vector<AffineLayer>& layers);

  Eigen::Index inputs() const { return inputs_; }
  Eigen::Index outputs() const { return outputs_; }

  // ReLU activations.
  Relaxation relax(const Box& box) const;
  Relaxation relax(const Box& box, const Activation& activation) const;
  // One row of c per constraint, over the outputs (the last layer's pre-activations).
  LinearLowerBounds lower_bounds(const Relaxation& relaxation, const Box& box,
                                 const Eigen::MatrixXd& c) const;

 private:
  struct Layer {
    Eigen::MatrixXd weights, magnitude;
    Eigen::VectorXd bias;
  };
  void add(Eigen::MatrixXd weights, Eigen::VectorXd bias);
  // Rows of `a`, linear forms of layer k's pre-activations, as linear functions of the inputs
  // that bound them from below (or above), with their rounding margins.
  LinearLowerBounds substitute(Eigen::MatrixXd a, std::size_t k, bool lower,
                               const Relaxation& relaxation, const Box& box) const;

  std::vector<Layer> layers_;
  Eigen::Index inputs_ = 0;
  Eigen::Index outputs_ = 0;
  Eigen::Index widest_ = 0;
};

// gamma_n = n u / (1 - n u), Higham's bound of the relative error of an n-term sum of products
// in floating point with unit roundoff u, for every order of summation. u is 8 double roundoffs:
// a substitution's products, its relaxation slopes and the concretisation each round once more
// than a plain evaluation does (offline/verify/README.md, "Soundness").
double rounding_gamma(Eigen::Index n);

// How much bisecting an input of width `width` promises to tighten a bound with slope `slope`
// and influence `influence` there (LinearLowerBounds::influence): their geometric mean times the
// width. The slope alone misses an input whose paths the relaxations' lower sides cut; the
// influence alone over-splits inputs whose paths cancel (offline/verify/README.md, "Method").
// The small constant keeps an input that neither sees in play.
double split_weight(double slope, double influence, double width);

// min and max over the box of f . [x; 1], and a corner where the minimum is reached.
double minimum(const Eigen::RowVectorXd& f, const Box& box);
double maximum(const Eigen::RowVectorXd& f, const Box& box);
Eigen::VectorXd minimizing_corner(const Eigen::RowVectorXd& f, const Box& box);

}  // namespace acas::offline::verify
