// The paper's search space for reward tuning: what the studies search by default.
#pragma once

#include "offline/optimize/search_space.h"

namespace acas::offline::tune {

// Alert, Reversal and Cease-Alert costs, each in [-1, 0] (NMAC is fixed at -1,
// schemas/reward.md); names as in the training config's "reward" section. The paper tuned these
// three; a study that tunes the combined-opening cost too names it in its parameters.
optimize::SearchSpace reward_search_space();

}  // namespace acas::offline::tune
