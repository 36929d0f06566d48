#include "offline/rl/reward.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace acas::offline {

void validate(const RewardConfig& config) {
  const std::pair<const char*, double> costs[] = {{"alert", config.alert},
                                                  {"reversal", config.reversal},
                                                  {"cease_alert", config.cease_alert},
                                                  {"combined_opening", config.combined_opening}};
  for (const auto& [name, value] : costs) {
    if (!std::isfinite(value) || value < -1.0 || value > 0.0) {
      throw std::invalid_argument(std::string("reward ") + name + " = " + std::to_string(value) +
                                  " is outside [-1, 0]");
    }
  }
}

bool combined_opening(const advisory::AdvisoryState& after) {
  const std::uint8_t action = after.previous_action();
  return after.alert_seconds() == 1 && advisory::vertical_sense(action) != 0 &&
         advisory::horizontal_sense(action) != 0;
}

double step_reward(const RewardConfig& config, const StepResult& step,
                   const advisory::AdvisoryState& after) {
  double r = step.nmac ? RewardConfig::kNmac : 0.0;
  r += step.events.alert ? config.alert : 0.0;
  r += step.events.reversal ? config.reversal : 0.0;
  r += step.events.cease ? config.cease_alert : 0.0;
  r += combined_opening(after) ? config.combined_opening : 0.0;
  return r;
}

}  // namespace acas::offline
