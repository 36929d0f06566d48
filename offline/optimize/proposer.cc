#include "offline/optimize/proposer.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "offline/common/counter_rng.h"
#include "offline/optimize/latin_hypercube.h"

namespace acas::offline::optimize {

namespace {

constexpr PendingStrategy kStrategies[] = {
    PendingStrategy::kConstantLiarMin, PendingStrategy::kConstantLiarMean,
    PendingStrategy::kConstantLiarMax, PendingStrategy::kKrigingBeliever};

void check_points(const SearchSpace& space, const Eigen::MatrixXd& points, const char* what) {
  if (points.rows() > 0 && points.cols() != space.dimension()) {
    throw std::invalid_argument(std::string("propose: ") + what + " points have " +
                                std::to_string(points.cols()) + " coordinates; the space has " +
                                std::to_string(space.dimension()));
  }
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    check_point(space, points.row(i).transpose(),
                std::string("propose: ") + what + " point " + std::to_string(i));
  }
}

double distance_to_nearest(const Eigen::MatrixXd& unit_points, const Eigen::VectorXd& u) {
  return (unit_points.rowwise() - u.transpose()).rowwise().norm().minCoeff();
}

// The candidate of a space-filling design farthest from every known point (unit cube).
Eigen::VectorXd farthest_candidate(const Eigen::MatrixXd& unit_known, int candidates,
                                   std::uint64_t seed) {
  const Eigen::MatrixXd c = latin_hypercube(candidates, unit_known.cols(), seed);
  Eigen::Index best = 0;
  double best_distance = -1;
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    const double distance = distance_to_nearest(unit_known, c.row(i).transpose());
    if (distance > best_distance) {
      best_distance = distance;
      best = i;
    }
  }
  return c.row(best).transpose();
}

double constant_lie(PendingStrategy strategy, const Eigen::VectorXd& y) {
  switch (strategy) {
    case PendingStrategy::kConstantLiarMin:
      return y.minCoeff();
    case PendingStrategy::kConstantLiarMean:
      return y.mean();
    case PendingStrategy::kConstantLiarMax:
      return y.maxCoeff();
    case PendingStrategy::kKrigingBeliever:
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void append(Eigen::MatrixXd& x, Eigen::VectorXd& y, const Eigen::VectorXd& point, double value) {
  x.conservativeResize(x.rows() + 1, Eigen::NoChange);
  x.row(x.rows() - 1) = point.transpose();
  y.conservativeResize(y.size() + 1);
  y[y.size() - 1] = value;
}

// The fantasized value at a point: the constant lie, or the current surrogate's mean there.
double lie_at(PendingStrategy strategy, double constant, const GaussianProcess& gp,
              const Eigen::VectorXd& point) {
  return strategy == PendingStrategy::kKrigingBeliever ? gp.predict(point).mean : constant;
}

}  // namespace

const char* to_string(PendingStrategy strategy) {
  switch (strategy) {
    case PendingStrategy::kConstantLiarMin:
      return "constant_liar_min";
    case PendingStrategy::kConstantLiarMean:
      return "constant_liar_mean";
    case PendingStrategy::kConstantLiarMax:
      return "constant_liar_max";
    case PendingStrategy::kKrigingBeliever:
      return "kriging_believer";
  }
  return "unknown";
}

PendingStrategy pending_strategy_from_string(const std::string& name) {
  std::string valid;
  for (PendingStrategy s : kStrategies) {
    if (name == to_string(s)) {
      return s;
    }
    valid += std::string(valid.empty() ? "" : ", ") + to_string(s);
  }
  throw std::invalid_argument("pending strategy '" + name + "' is not one of " + valid);
}

void validate(const ProposerOptions& options) {
  validate(options.fit);
  validate(options.ei);
  if (!std::isfinite(options.min_distance) || options.min_distance < 0) {
    throw std::invalid_argument("propose: min_distance must be finite and >= 0");
  }
  if (options.fallback_candidates < 1) {
    throw std::invalid_argument("propose: fallback_candidates must be >= 1");
  }
}

Proposal propose(const SearchSpace& space, const Eigen::MatrixXd& completed_x,
                 const Eigen::VectorXd& completed_y, const Eigen::MatrixXd& pending_x,
                 Eigen::Index count, const ProposerOptions& options, std::uint64_t seed) {
  validate(space);
  validate(options);
  if (completed_x.rows() < 2 || completed_y.size() != completed_x.rows()) {
    throw std::invalid_argument(
        "propose: needs at least 2 completed trials with one objective "
        "value each (has " +
        std::to_string(completed_x.rows()) + " points and " + std::to_string(completed_y.size()) +
        " values): run the initial design first");
  }
  if (!completed_y.allFinite()) {
    throw std::invalid_argument(
        "propose: a completed objective value is not finite (leave failed trials out)");
  }
  if (count < 1) {
    throw std::invalid_argument("propose: count must be >= 1");
  }
  check_points(space, completed_x, "completed");
  check_points(space, pending_x, "pending");

  const GaussianProcess fitted = fit_gaussian_process(space, completed_x, completed_y, options.fit,
                                                      CounterRng(seed, 0).next());
  const double constant = constant_lie(options.pending, completed_y);
  Eigen::MatrixXd x = completed_x;
  Eigen::VectorXd y = completed_y;
  GaussianProcess gp = fitted;
  for (Eigen::Index i = 0; i < pending_x.rows(); ++i) {
    const Eigen::VectorXd point = pending_x.row(i).transpose();
    append(x, y, point, lie_at(options.pending, constant, gp, point));
    gp = fitted.conditioned_on(x, y);
  }

  Proposal proposal{Eigen::MatrixXd(count, space.dimension()), Eigen::VectorXd::Zero(count),
                    fitted.hyperparameters(), fitted.scaling()};
  for (Eigen::Index j = 0; j < count; ++j) {
    CounterRng rng(seed, static_cast<std::uint64_t>(j) + 1);
    const EiMaximum m = maximize_expected_improvement(gp, y.minCoeff(), options.ei, rng.next());
    Eigen::VectorXd point = m.x;
    const Eigen::MatrixXd unit_known = to_unit(space, x);
    const Eigen::VectorXd unit_point = to_unit(space, point.transpose()).transpose();
    if (distance_to_nearest(unit_known, unit_point) < options.min_distance) {
      const Eigen::VectorXd far =
          farthest_candidate(unit_known, options.fallback_candidates, rng.next());
      point = clip_to_space(space, from_unit(space, far.transpose()).transpose());
    } else {
      proposal.expected_improvement[j] = m.value;
    }
    proposal.points.row(j) = point.transpose();
    if (j + 1 < count) {
      append(x, y, point, lie_at(options.pending, constant, gp, point));
      gp = fitted.conditioned_on(x, y);
    }
  }
  return proposal;
}

}  // namespace acas::offline::optimize
