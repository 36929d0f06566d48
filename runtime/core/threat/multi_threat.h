// The multi-threat rule: one advisory from the Q rows of every tracked intruder, each row the
// network's answer to that intruder alone. The unit takes the action whose worst value over all
// threats is best (max-min for Q-values, min-max for costs): the advisory that is least bad
// against the most dangerous intruder for that advisory. With one threat this is exactly
// mlp::select_output on its row, so a single-intruder encounter flies the same in flight and in
// the offline evaluator, which calls this function too (offline/eval/policy.cc). README.md here
// explains the choice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/advisory/actions.h"
#include "runtime/core/mlp/model_view.h"

namespace acas::threat {

enum class ThreatStatus : std::uint8_t {
  kOk,
  kNoThreats,      // zero rows
  kShortInput,     // q holds fewer than threats x kActionCount values
  kShortCombined,  // combined is neither empty nor kActionCount long
  kNonFinite,      // a NaN or infinite value: no order exists, nothing is chosen
};
const char* to_string(ThreatStatus status);

struct Choice {
  std::uint8_t action = advisory::kClearOfConflict;
  // The row that is worst for the chosen action (the lowest such row on ties): the threat the
  // advisory answers, reported in ADVISORY.ThreatId.
  std::size_t threat = 0;
};

// q: `threats` rows of kActionCount values, row-major. `combined`, when not empty, receives the
// worst value of each action over all rows (what the choice maximises, or minimises for costs).
// On a status other than kOk `choice` and `combined` are left as they were.
ThreatStatus choose(std::span<const float> q, std::size_t threats, mlp::OutputRule rule,
                    std::span<float> combined, Choice& choice);

}  // namespace acas::threat
