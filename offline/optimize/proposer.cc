#include "offline/optimize/proposer.h"

#include <cmath>
#include <limits>
#include <optional>
#include <span>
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

// The fantasized value at a point: the constant lie, or the current surrogate's mean there.
double lie_at(PendingStrategy strategy, double constant, const GaussianProcess& gp,
              const Eigen::VectorXd& point) {
  return strategy == PendingStrategy::kKrigingBeliever ? gp.predict(point).mean : constant;
}

// The seed's streams the constraints' fits draw from: beyond those of any batch's points.
constexpr std::uint64_t kConstraintStream = std::uint64_t{1} << 32;

// What a proposal is conditioned on: the completed points, then the believed ones, with the
// objective's values and each constraint's, and the surrogates conditioned on them with the
// hyperparameters fitted on the completed trials.
struct Conditioned {
  GaussianProcess objective;
  std::vector<GaussianProcess> constraints;
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  std::vector<Eigen::VectorXd> values;  // per constraint, one per row of x

  std::vector<ConstraintSurrogate> limits(const std::vector<OutcomeConstraint>& spec) const {
    std::vector<ConstraintSurrogate> out;
    for (std::size_t k = 0; k < spec.size(); ++k) {
      out.push_back({&constraints[k], spec[k].limit});
    }
    return out;
  }
};

void push_back(Eigen::VectorXd& v, double value) {
  v.conservativeResize(v.size() + 1);
  v[v.size() - 1] = value;
}

// Conditions every surrogate on `point` as if measured: the objective at `value`, each constraint
// at its surrogate's mean there.
void believe(Conditioned& c, const GaussianProcess& fitted,
             const std::vector<GaussianProcess>& fitted_constraints, const Eigen::VectorXd& point,
             double value) {
  c.x.conservativeResize(c.x.rows() + 1, Eigen::NoChange);
  c.x.row(c.x.rows() - 1) = point.transpose();
  push_back(c.y, value);
  c.objective = fitted.conditioned_on(c.x, c.y);
  for (std::size_t k = 0; k < c.constraints.size(); ++k) {
    push_back(c.values[k], c.constraints[k].predict(point).mean);
    c.constraints[k] = fitted_constraints[k].conditioned_on(c.x, c.values[k]);
  }
}

double feasibility_at(std::span<const ConstraintSurrogate> limits, const Eigen::VectorXd& point) {
  double p = 1.0;
  for (const ConstraintSurrogate& c : limits) {
    p *= probability_of_feasibility(c, point, nullptr);
  }
  return p;
}

struct Incumbent {
  std::optional<double> best;  // the smallest value of a point whose constraints all hold
  Eigen::Index row = 0;        // that point, or (none holds) the one most likely feasible
};

Incumbent incumbent(const Conditioned& c, const std::vector<OutcomeConstraint>& spec,
                    std::span<const ConstraintSurrogate> limits) {
  Incumbent in;
  for (Eigen::Index i = 0; i < c.x.rows(); ++i) {
    bool feasible = true;
    for (std::size_t k = 0; k < spec.size(); ++k) {
      feasible = feasible && c.values[k][i] <= spec[k].limit;
    }
    if (feasible && (!in.best || c.y[i] < *in.best)) {
      in = {c.y[i], i};
    }
  }
  if (!in.best) {
    double most = -1.0;
    for (Eigen::Index i = 0; i < c.x.rows(); ++i) {
      const double p = feasibility_at(limits, c.x.row(i).transpose());
      if (p > most) {
        most = p;
        in.row = i;
      }
    }
  }
  return in;
}

void check_constraints(const std::vector<OutcomeConstraint>& constraints, Eigen::Index completed) {
  for (const OutcomeConstraint& c : constraints) {
    if (c.completed.size() != completed || !c.completed.allFinite() || !std::isfinite(c.limit)) {
      throw std::invalid_argument("propose: constraint " + c.name + " needs a finite limit and " +
                                  std::to_string(completed) +
                                  " finite values, one per completed trial (has " +
                                  std::to_string(c.completed.size()) + ")");
    }
  }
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
                 Eigen::Index count, const ProposerOptions& options, std::uint64_t seed,
                 const std::vector<OutcomeConstraint>& constraints) {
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
  check_constraints(constraints, completed_x.rows());

  const GaussianProcess fitted = fit_gaussian_process(space, completed_x, completed_y, options.fit,
                                                      CounterRng(seed, 0).next());
  std::vector<GaussianProcess> fitted_constraints;
  std::vector<Eigen::VectorXd> values;
  for (std::size_t k = 0; k < constraints.size(); ++k) {
    fitted_constraints.push_back(
        fit_gaussian_process(space, completed_x, constraints[k].completed, options.fit,
                             CounterRng(seed, kConstraintStream + k).next()));
    values.push_back(constraints[k].completed);
  }
  const double constant = constant_lie(options.pending, completed_y);
  Conditioned c{fitted, fitted_constraints, completed_x, completed_y, values};
  for (Eigen::Index i = 0; i < pending_x.rows(); ++i) {
    const Eigen::VectorXd point = pending_x.row(i).transpose();
    believe(c, fitted, fitted_constraints, point,
            lie_at(options.pending, constant, c.objective, point));
  }

  Proposal proposal{Eigen::MatrixXd(count, space.dimension()), Eigen::VectorXd::Zero(count),
                    Eigen::VectorXd::Ones(count), fitted.hyperparameters(), fitted.scaling()};
  for (Eigen::Index j = 0; j < count; ++j) {
    CounterRng rng(seed, static_cast<std::uint64_t>(j) + 1);
    const std::vector<ConstraintSurrogate> limits = c.limits(constraints);
    const Incumbent in = incumbent(c, constraints, limits);
    const EiMaximum m =
        maximize_acquisition(c.objective, limits, in.best, in.row, options.ei, rng.next());
    Eigen::VectorXd point = m.x;
    const Eigen::MatrixXd unit_known = to_unit(space, c.x);
    const Eigen::VectorXd unit_point = to_unit(space, point.transpose()).transpose();
    if (distance_to_nearest(unit_known, unit_point) < options.min_distance) {
      const Eigen::VectorXd far =
          farthest_candidate(unit_known, options.fallback_candidates, rng.next());
      point = clip_to_space(space, from_unit(space, far.transpose()).transpose());
    } else {
      proposal.expected_improvement[j] = m.value;
    }
    proposal.points.row(j) = point.transpose();
    proposal.feasibility[j] = feasibility_at(limits, point);
    if (j + 1 < count) {
      believe(c, fitted, fitted_constraints, point,
              lie_at(options.pending, constant, c.objective, point));
    }
  }
  return proposal;
}

}  // namespace acas::offline::optimize
