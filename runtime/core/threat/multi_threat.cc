#include "runtime/core/threat/multi_threat.h"

#include <array>
#include <cmath>

#include "runtime/core/mlp/engine.h"

namespace acas::threat {

namespace {

constexpr std::size_t kActions = advisory::kActionCount;

// True when `candidate` is worse than `current` under the rule: a lower Q-value, a higher cost.
bool worse(float candidate, float current, mlp::OutputRule rule) {
  return rule == mlp::OutputRule::kArgMax ? candidate < current : candidate > current;
}

bool all_finite(std::span<const float> values) {
  for (const float v : values) {
    if (!std::isfinite(v)) {
      return false;
    }
  }
  return true;
}

}  // namespace

const char* to_string(ThreatStatus status) {
  switch (status) {
    case ThreatStatus::kOk:
      return "ok";
    case ThreatStatus::kNoThreats:
      return "no threats";
    case ThreatStatus::kShortInput:
      return "fewer Q-values than threats x actions";
    case ThreatStatus::kShortCombined:
      return "combined row of the wrong length";
    case ThreatStatus::kNonFinite:
      return "non-finite Q-value";
  }
  return "unknown";
}

ThreatStatus choose(std::span<const float> q, std::size_t threats, mlp::OutputRule rule,
                    std::span<float> combined, Choice& choice) {
  if (threats == 0) {
    return ThreatStatus::kNoThreats;
  }
  if (q.size() / kActions < threats) {
    return ThreatStatus::kShortInput;
  }
  if (!combined.empty() && combined.size() != kActions) {
    return ThreatStatus::kShortCombined;
  }
  const std::span<const float> rows = q.first(threats * kActions);
  if (!all_finite(rows)) {
    return ThreatStatus::kNonFinite;
  }
  // worst[a]: the worst value of action a over all rows; worst_row[a]: the first row holding it.
  std::array<float, kActions> worst{};
  std::array<std::size_t, kActions> worst_row{};
  for (std::size_t a = 0; a < kActions; ++a) {
    worst[a] = rows[a];
  }
  for (std::size_t t = 1; t < threats; ++t) {
    for (std::size_t a = 0; a < kActions; ++a) {
      const float v = rows[t * kActions + a];
      if (worse(v, worst[a], rule)) {
        worst[a] = v;
        worst_row[a] = t;
      }
    }
  }
  const std::uint16_t action = mlp::select_output(worst, rule);
  choice.action = static_cast<std::uint8_t>(action);
  choice.threat = worst_row[action];
  if (!combined.empty()) {
    for (std::size_t a = 0; a < kActions; ++a) {
      combined[a] = worst[a];
    }
  }
  return ThreatStatus::kOk;
}

}  // namespace acas::threat
