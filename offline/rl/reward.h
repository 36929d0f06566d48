// The reward model (schemas/reward.md): a per-step reward from the step's events, NMAC fixed at
// -1, the tunable costs in [-1, 0]. The events come from the flight code's AdvisoryState, so what
// is charged is exactly what the metrics count.
#pragma once

#include "offline/sim/closed_loop.h"
#include "runtime/core/advisory/advisory_state.h"

namespace acas::offline {

struct RewardConfig {
  static constexpr double kNmac = -1.0;  // fixed: the scale every other cost is relative to
  // The paper's untuned defaults.
  double alert = -0.01;        // every step with an alert issued
  double reversal = -0.05;     // a step whose advisory reverses an axis' sense
  double cease_alert = -0.05;  // the step on which an alert ends (COC after an alert)
  // The paper's future work, off by default: the step on which an alert opens with a sense on
  // both axes, so that a policy opens with one axis and combines later if it must.
  double combined_opening = 0.0;
};

// Throws std::invalid_argument naming the cost outside [-1, 0].
void validate(const RewardConfig& config);

// Whether the advisory just recorded in `after` opened an alert with a sense on both axes
// (CLIMB-LEFT, CLIMB-RIGHT, DESCEND-LEFT, DESCEND-RIGHT right after COC). The flight code does
// not count this event; its state holds what it takes: the advisory just issued, and an alert
// that has lasted one cycle is one that has just opened.
bool combined_opening(const advisory::AdvisoryState& after);

// `after`: the run's advisory state once `step` has been flown (EncounterRun::state().advisory).
double step_reward(const RewardConfig& config, const StepResult& step,
                   const advisory::AdvisoryState& after);

}  // namespace acas::offline
