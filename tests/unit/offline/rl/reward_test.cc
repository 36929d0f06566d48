// The reward of schemas/reward.md, term by term.
#include "offline/rl/reward.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "offline/rl/environment_pool.h"
#include "offline/rl/trainer.h"

namespace acas::offline {
namespace {

using advisory::AdvisoryState;
using advisory::combine;
using advisory::Horizontal;
using advisory::kClearOfConflict;
using advisory::Vertical;

constexpr std::uint8_t kCoc = kClearOfConflict;
constexpr std::uint8_t kClimb = combine(Vertical::kClimb, Horizontal::kClear);
constexpr std::uint8_t kLeft = combine(Vertical::kClear, Horizontal::kLeft);
constexpr std::uint8_t kClimbLeft = combine(Vertical::kClimb, Horizontal::kLeft);
constexpr std::uint8_t kDescendRight = combine(Vertical::kDescend, Horizontal::kRight);

// The combined-opening event after each advisory of `actions`, flown from `state`.
std::vector<bool> openings(std::vector<std::uint8_t> actions, AdvisoryState state = {}) {
  std::vector<bool> out;
  for (const std::uint8_t action : actions) {
    state.update(action);
    out.push_back(combined_opening(state));
  }
  return out;
}

TEST(Reward, EachEventCostsItsTermAndTheyAdd) {
  const RewardConfig c;  // -0.01, -0.05, -0.05
  const AdvisoryState clear;
  StepResult s;
  EXPECT_EQ(step_reward(c, s, clear), 0.0);
  s.events.alert = true;
  EXPECT_DOUBLE_EQ(step_reward(c, s, clear), -0.01);
  s.events.reversal = true;
  EXPECT_DOUBLE_EQ(step_reward(c, s, clear), -0.06);
  s.nmac = true;
  EXPECT_DOUBLE_EQ(step_reward(c, s, clear), -1.06);
  StepResult cease;
  cease.events.cease = true;
  EXPECT_DOUBLE_EQ(step_reward(c, cease, clear), -0.05);
}

TEST(Reward, ACombinedOpeningIsFreeByDefaultAndChargedWhenConfigured) {
  AdvisoryState opened;
  StepResult s;
  s.events = opened.update(kClimbLeft);
  RewardConfig c;
  EXPECT_DOUBLE_EQ(step_reward(c, s, opened), -0.01);
  c.combined_opening = -0.2;
  EXPECT_DOUBLE_EQ(step_reward(c, s, opened), -0.21);
  s.events = opened.update(kClimbLeft);  // the same advisory, a second later: only the alert
  EXPECT_DOUBLE_EQ(step_reward(c, s, opened), -0.01);
}

TEST(Reward, ACombinedOpeningIsAnAlertThatOpensOnBothAxes) {
  for (std::uint8_t a = 0; a < advisory::kActionCount; ++a) {
    const bool both = advisory::vertical_sense(a) != 0 && advisory::horizontal_sense(a) != 0;
    EXPECT_EQ(openings({a}), std::vector<bool>{both}) << advisory::action_name(a);
  }
  // COC throughout, then an opening on both axes held, then another alert after COC.
  EXPECT_EQ(openings({kCoc, kCoc, kClimbLeft, kClimbLeft, kCoc, kDescendRight}),
            (std::vector<bool>{false, false, true, false, false, true}));
  // A single-axis opening that adds the second axis later is free, either way round.
  EXPECT_EQ(openings({kClimb, kClimbLeft, kClimbLeft}), (std::vector<bool>{false, false, false}));
  EXPECT_EQ(openings({kLeft, kClimbLeft, kDescendRight}), (std::vector<bool>{false, false, false}));
  // A state resumed from a checkpoint: within an alert, and clear of conflict.
  EXPECT_EQ(openings({kClimbLeft}, AdvisoryState(kClimb, 5, 1, 0)), std::vector<bool>{false});
  EXPECT_EQ(openings({kClimbLeft}, AdvisoryState(kCoc, 0, 1, -1)), std::vector<bool>{true});
}

// Training charges the event on the step it happens, from the state after the step: with every
// other cost 0, a transition is charged exactly when its action has both senses and its
// observation says the alert had not begun (its alert_seconds is 0).
TEST(Reward, TrainingChargesACombinedOpeningOnItsStep) {
  TrainConfig c;
  c.environments = 8;
  c.threads = 1;
  c.hidden = {8};
  c.reward = {.alert = 0.0, .reversal = 0.0, .cease_alert = 0.0, .combined_opening = -0.5};
  EnvironmentPool pool(c, 1, 2);
  std::uint64_t next = 0;
  pool.start_all(next);
  ReplayBuffer replay(1600, obs::kFeatureCount);
  const FloatMlp online = initial_network(c);
  for (int t = 0; t < 200; ++t) {
    pool.step(online, 1.0, 1, replay, next, [](std::uint8_t) {});
  }
  std::size_t charged = 0;
  std::size_t held = 0;  // combined advisories within an alert: free
  for (std::size_t i = 0; i < replay.size(); ++i) {
    const std::uint8_t a = replay.action()[i];
    const bool both = advisory::vertical_sense(a) != 0 && advisory::horizontal_sense(a) != 0;
    const bool opens = replay.obs()(obs::kAlertSeconds, static_cast<Eigen::Index>(i)) == 0.0F;
    const float reward = replay.reward()[i];
    const bool nmac = reward <= -1.0F;
    EXPECT_EQ(reward - (nmac ? -1.0F : 0.0F), both && opens ? -0.5F : 0.0F) << i;
    charged += both && opens ? 1 : 0;
    held += both && !opens ? 1 : 0;
  }
  EXPECT_GT(charged, 50u);
  EXPECT_GT(held, 50u);
}

TEST(Reward, CostsMustLieInMinusOneToZero) {
  RewardConfig c;
  EXPECT_NO_THROW(validate(c));
  c.alert = 0.1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.reversal = -1.5;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = {};
  c.cease_alert = -1.0;
  EXPECT_NO_THROW(validate(c));
  c = {};
  c.combined_opening = -1.0;
  EXPECT_NO_THROW(validate(c));
  for (const double bad : {0.05, -1.01, std::nan("")}) {
    c.combined_opening = bad;
    try {
      validate(c);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("reward combined_opening"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace acas::offline
