// The tuner's next points: "give me the next k points, given these completed (x, y) and these
// pending x" -- the one question a study driver asks, whether trials run one at a time, in
// asynchronous batches on local workers, or as Slurm job arrays.
//
// The surrogate is fitted (hyperparameters included) on the completed trials only. Each pending
// point, and each point already chosen in this batch, is then given a fantasized objective value
// and the surrogate is conditioned on it with the same hyperparameters; the next point maximizes
// expected improvement under that surrogate. Strategies (Ginsbourger, Le Riche, Carraro 2010):
// constant liar with the lie the minimum, mean or maximum of the observed values, or kriging
// believer (the lie is the surrogate's own mean there). See schemas/tune.md, "Proposals".
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "offline/optimize/expected_improvement.h"
#include "offline/optimize/gaussian_process.h"
#include "offline/optimize/search_space.h"

namespace acas::offline::optimize {

enum class PendingStrategy {
  kConstantLiarMin,
  kConstantLiarMean,
  kConstantLiarMax,
  kKrigingBeliever,
};

// "constant_liar_min", "constant_liar_mean", "constant_liar_max", "kriging_believer".
const char* to_string(PendingStrategy strategy);
// Throws std::invalid_argument listing the valid names.
PendingStrategy pending_strategy_from_string(const std::string& name);

struct ProposerOptions {
  // Kriging believer, chosen on measurements (tools/bench/tune_bench, docs/performance.md): with
  // 3 pending points every constant liar's median regret on Branin and Hartmann-3 is 4.7 to 260
  // times kriging believer's. A constant lie moves the surrogate's mean wherever the pending
  // point correlates with, and the fitted length scales of smooth objectives span much of the
  // box: the minimum lie makes the whole neighbourhood look like the incumbent and stacks the
  // batch next to the pending point; the mean or maximum lie (worse still with an unstable
  // training's large score among the values) walls it off. Believing the surrogate's own mean
  // leaves the mean where it is and only removes the variance a pending point will resolve,
  // which is what a running trial does.
  PendingStrategy pending = PendingStrategy::kKrigingBeliever;
  GpFitOptions fit;
  EiMaximizerOptions ei;
  // A proposal closer than this (unit-cube distance) to a completed, pending or already chosen
  // point is replaced by the candidate farthest from all of them: EI can only repeat a point
  // when the surrogate sees nothing left to gain, and a repeat would waste a trial.
  double min_distance = 1e-6;
  int fallback_candidates = 1000;
};

void validate(const ProposerOptions& options);

// An inequality constraint c(x) <= limit on an outcome each trial measures beside its objective
// (a study: a certification gate), observed at every completed point.
struct OutcomeConstraint {
  std::string name;
  Eigen::VectorXd completed;  // c at each row of completed_x
  double limit = 0.0;
};

struct Proposal {
  Eigen::MatrixXd points;  // count rows, in the space's units
  // The acquisition of each point under the surrogates it was chosen with: EI, times the
  // probability of feasibility with constraints (0 for a space-filling fallback).
  Eigen::VectorXd expected_improvement;
  // The probability that every constraint holds at each point (1 without constraints).
  Eigen::VectorXd feasibility;
  // The surrogate fitted on the completed trials (for reports: slices of its mean and variance).
  GpHyperparameters hyperparameters;
  OutputScaling scaling;
};

// Needs at least 2 completed trials (run the initial design first); failed trials, which have no
// objective value, are left out by the caller. Every point must lie in the space. Deterministic
// for a given seed: pass a different one per call, e.g. CounterRng(study_seed, trials).next().
//
// With constraints, each gets its own surrogate (hyperparameters fitted on the completed trials,
// restarts from stream 2^32 + k of the seed), pending and already chosen points get its mean
// there as their believed value whatever the objective's strategy (a lie has no meaning for an
// outcome that is not minimized), and the acquisition is constrained EI over the best point
// whose constraint values all hold (acquisition_at): the search stays out of regions where a
// constraint is likely violated even where the objective looks good.
//
// Throws std::invalid_argument naming the bad input; std::runtime_error as fit_gaussian_process.
Proposal propose(const SearchSpace& space, const Eigen::MatrixXd& completed_x,
                 const Eigen::VectorXd& completed_y, const Eigen::MatrixXd& pending_x,
                 Eigen::Index count, const ProposerOptions& options, std::uint64_t seed,
                 const std::vector<OutcomeConstraint>& constraints = {});

}  // namespace acas::offline::optimize
