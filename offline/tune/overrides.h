// The paper's hand overrides of the optimizer: trials chosen by a person rather than by expected
// improvement, queued like any other point.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "offline/optimize/search_space.h"

namespace acas::offline::tune {

// count points evenly spaced on the segment from `from` to `to` (rows). Without the ends they
// are strictly between, at i / (count + 1) for i = 1 .. count, since the ends are usually trials
// already run; with them, at i / (count - 1) for i = 0 .. count - 1 (count >= 2).
// Throws std::invalid_argument if an end lies outside the space or count is too small.
Eigen::MatrixXd linear_sweep(const optimize::SearchSpace& space, const Eigen::VectorXd& from,
                             const Eigen::VectorXd& to, Eigen::Index count,
                             bool include_ends = false);

// A Latin hypercube of count points in the box center +- half_widths intersected with the space
// (the box is clipped, not the points, so the design stays stratified within what is left).
// A zero half width holds that parameter at the center's value. Throws std::invalid_argument if
// the center lies outside the space, a half width is negative or not finite, or count < 1.
Eigen::MatrixXd box_samples(const optimize::SearchSpace& space, const Eigen::VectorXd& center,
                            const Eigen::VectorXd& half_widths, Eigen::Index count,
                            std::uint64_t seed);

}  // namespace acas::offline::tune
