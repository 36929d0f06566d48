// Symbolic linear bounds of a ReLU network over a box of inputs (the symbolic interval
// propagation of ReluVal and Neurify): every neuron carries a lower and an upper linear function
// of the inputs, valid over the whole box; an unstable ReLU is relaxed by the line through its
// concrete range's ends (upper) and the same slope through the origin (lower).
//
// The arithmetic is double on the network's float32 weights (exact in double); `margin()` bounds
// its rounding, so that a bound less its margin is sound for the exact network
// (offline/verify/README.md, "Soundness").
#pragma once

#include <Eigen/Core>
#include <vector>

#include "offline/model/float_mlp.h"
#include "offline/verify/property.h"

namespace acas::offline::verify {

// One linear function of the inputs per row: row . [x; 1].
using LinearFunctions = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SymbolicOutputs {
  LinearFunctions lower, upper;  // outputs x (inputs + 1)
  // Per output, a bound of the rounding error of the bounds' double arithmetic.
  Eigen::VectorXd error;
};

class NetworkBounds {
 public:
  // The network from its normalised inputs to its raw outputs (before the output affine).
  explicit NetworkBounds(const FloatMlp& model);

  Eigen::Index inputs() const { return inputs_; }
  Eigen::Index outputs() const { return outputs_; }

  SymbolicOutputs propagate(const Box& box) const;

  // A linear function of the inputs that is <= c . y over the box, in exact arithmetic.
  static Eigen::RowVectorXd lower_of(const SymbolicOutputs& s, const Eigen::VectorXd& c);
  // How far rounding may have carried the least value of c . y's lower bound above the exact.
  static double margin(const SymbolicOutputs& s, const Eigen::VectorXd& c);

 private:
  struct Layer {
    Eigen::MatrixXd positive, negative, magnitude;
    Eigen::VectorXd bias;
  };
  std::vector<Layer> layers_;
  Eigen::Index inputs_ = 0;
  Eigen::Index outputs_ = 0;
};

// min and max over the box of f . [x; 1], and a corner where the minimum is reached.
double minimum(const Eigen::RowVectorXd& f, const Box& box);
double maximum(const Eigen::RowVectorXd& f, const Box& box);
Eigen::VectorXd minimizing_corner(const Eigen::RowVectorXd& f, const Box& box);

}  // namespace acas::offline::verify
