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
// network (offline/verify/README.md, "Soundness").
#pragma once

#include <Eigen/Core>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/verify/property.h"

namespace acas::offline::verify {

// One linear function of the inputs per row: row . [x; 1].
using LinearFunctions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The relaxation of every hidden ReLU over one box: lower slope a (h >= a z), upper slope s and
// intercept t (h <= s z + t).
struct Relaxation {
  std::vector<Eigen::VectorXd> lower_slope, upper_slope, upper_intercept;
};

// c_r . y >= functions.row(r) . [x; 1] - margin(r) at every input of the box.
struct LinearLowerBounds {
  LinearFunctions functions;
  Eigen::VectorXd margin;
};

class NetworkBounds {
 public:
  // The network from its normalised inputs to its raw outputs (before the output affine).
  explicit NetworkBounds(const FloatMlp& model);

  Eigen::Index inputs() const { return inputs_; }
  Eigen::Index outputs() const { return outputs_; }

  Relaxation relax(const Box& box) const;
  // One row of c per constraint, over the outputs.
  LinearLowerBounds lower_bounds(const Relaxation& relaxation, const Box& box,
                                 const Eigen::MatrixXd& c) const;

 private:
  struct Layer {
    Eigen::MatrixXd weights, magnitude;
    Eigen::VectorXd bias;
  };
  // Rows of `a`, linear forms of layer k's pre-activations, as linear functions of the inputs
  // that bound them from below (or above), with their rounding margins.
  LinearLowerBounds substitute(Eigen::MatrixXd a, std::size_t k, bool lower,
                               const Relaxation& relaxation, const Box& box) const;

  std::vector<Layer> layers_;
  Eigen::Index inputs_ = 0;
  Eigen::Index outputs_ = 0;
  Eigen::Index widest_ = 0;
};

// min and max over the box of f . [x; 1], and a corner where the minimum is reached.
double minimum(const Eigen::RowVectorXd& f, const Box& box);
double maximum(const Eigen::RowVectorXd& f, const Box& box);
Eigen::VectorXd minimizing_corner(const Eigen::RowVectorXd& f, const Box& box);

}  // namespace acas::offline::verify
