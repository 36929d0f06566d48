// One box's step of a branch and bound over a network's inputs: whether the back-substituted
// linear bounds refute every unsafe conjunction over the box, and if not, where to look for a
// counterexample and which constraint to split for. The float verifier (over inputs) and the
// state verifier (over encounter states, through the observation's bounds) share it.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "offline/verify/network_bounds.h"
#include "offline/verify/property.h"

namespace acas::offline::verify {

// Every constraint of every conjunction, one per row, in order.
Eigen::MatrixXd constraint_rows(const std::vector<Conjunction>& unsafe, Eigen::Index outputs);

struct Refutation {
  bool safe = false;  // every conjunction has a constraint unmet over the whole box
  // Per live conjunction, the corner that minimises the sum of its constraints' lower bounds.
  std::vector<Eigen::VectorXd> corners;
  // The lower bound of the live constraint nearest to refutation: its slopes say which input
  // weighs most, and toward which end it dips.
  Eigen::RowVectorXd live_row;
  // The same constraint's influence of each input (LinearLowerBounds::influence).
  Eigen::RowVectorXd live_influence;
};

// `rows` is constraint_rows(unsafe, ...); `box` in the network's normalised inputs.
Refutation refute(const NetworkBounds& bounds, const Eigen::MatrixXd& rows,
                  const std::vector<Conjunction>& unsafe, const Box& box);

}  // namespace acas::offline::verify
