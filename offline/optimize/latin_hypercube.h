// Latin hypercube designs (McKay, Beckman, Conover 1979): n points such that, in every dimension,
// each of the n equal strata [k/n, (k+1)/n) holds exactly one point. The tuner's initial design
// and the "samples in a box around a trial" override both draw from here.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "offline/optimize/search_space.h"

namespace acas::offline::optimize {

// n points (rows) in [0, 1)^d, uniform within their strata. With candidates > 1, that many designs
// are drawn and the one whose closest pair of points is farthest apart is kept (maximin), which
// avoids the near-diagonal designs plain LHS sometimes gives. Candidate c draws from
// CounterRng(seed, c), so a design depends only on (n, d, seed, candidates).
// Throws std::invalid_argument if n < 1, d < 1 or candidates < 1.
Eigen::MatrixXd latin_hypercube(Eigen::Index n, Eigen::Index d, std::uint64_t seed,
                                int candidates = 1);

// The same design mapped into the space's box (validated first).
Eigen::MatrixXd latin_hypercube(const SearchSpace& space, Eigen::Index n, std::uint64_t seed,
                                int candidates = 1);

// The smallest Euclidean distance between two rows (infinity for fewer than two rows).
double min_pairwise_distance(const Eigen::MatrixXd& points);

}  // namespace acas::offline::optimize
