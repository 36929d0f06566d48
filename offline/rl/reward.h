// The reward model (schemas/reward.md): a per-step reward from the step's events, NMAC fixed at
// -1, the three tunable costs in [-1, 0]. The events come from the flight code's AdvisoryState,
// so what is charged is exactly what the metrics count.
#pragma once

#include "offline/sim/closed_loop.h"

namespace acas::offline {

struct RewardConfig {
  static constexpr double kNmac = -1.0;  // fixed: the scale every other cost is relative to
  // The paper's untuned defaults.
  double alert = -0.01;        // every step with an alert issued
  double reversal = -0.05;     // a step whose advisory reverses an axis' sense
  double cease_alert = -0.05;  // the step on which an alert ends (COC after an alert)
};

// Throws std::invalid_argument naming the cost outside [-1, 0].
void validate(const RewardConfig& config);

double step_reward(const RewardConfig& config, const StepResult& step);

}  // namespace acas::offline
