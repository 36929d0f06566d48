// What is evaluated is what flies: encounters flown in closed loop through the flight core (frames
// built by the codec, sync mode, one Reset per encounter) get, cycle for cycle, the advisories and
// Q-values of the offline evaluator's EnginePolicy on the same blob and the same states, and the
// advisories of the evaluator itself (fly_encounters), without and with the blob's look-ahead.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "offline/eval/evaluate.h"
#include "offline/eval/policy.h"
#include "offline/sim/closed_loop.h"
#include "offline/sim/uniform_generator.h"
#include "runtime/core/fc/flight_core.h"
#include "runtime/core/lookahead/lookahead.h"
#include "tests/unit/runtime/core/fc/fc_test_support.h"

namespace acas::fc {
namespace {

// Shifts the random network's clear-of-conflict output so that it wins about half the time on
// these encounters (flown unequipped): the comparison then covers alerts, clear of conflict and
// the changes between them, as a trained network would produce.
void balance_clear_of_conflict(offline::QuantizedModel& model,
                               const std::vector<offline::Encounter>& encounters) {
  mlp::Engine engine;
  std::vector<std::byte> arena(config::kArenaBytes);
  ASSERT_EQ(engine.init(model.view(), testing::best_kernel(), arena), mlp::EngineStatus::kOk);
  std::vector<float> margins;
  for (const offline::Encounter& encounter : encounters) {
    offline::EncounterRun run(encounter, offline::DynamicsConfig{});
    while (!run.done()) {
      std::array<float, obs::kFeatureCount> observation{};
      std::array<float, advisory::kActionCount> q{};
      run.observe(observation);
      ASSERT_EQ(engine.infer(observation, 1, q), mlp::EngineStatus::kOk);
      float best_alert = -INFINITY;
      for (std::size_t a = 0; a < q.size(); ++a) {
        best_alert = a == advisory::kClearOfConflict ? best_alert : std::max(best_alert, q[a]);
      }
      margins.push_back(best_alert - q[advisory::kClearOfConflict]);
      run.step(advisory::kClearOfConflict);
    }
  }
  std::nth_element(margins.begin(),
                   margins.begin() + static_cast<std::ptrdiff_t>(margins.size() / 2),
                   margins.end());
  model.layers.back().out_offset[advisory::kClearOfConflict] += margins[margins.size() / 2];
}

class OfflineEquivalence : public ::testing::TestWithParam<std::uint8_t> {};

TEST_P(OfflineEquivalence, SingleIntruderAdvisoriesEqualTheOfflineEnginePolicy) {
  const std::uint8_t horizon = GetParam();
  const std::size_t rows = lookahead::rows_per_intruder(horizon);
  const std::vector<offline::Encounter> encounters =
      offline::generate_uniform_set({}, {}, 24, 0.5, 31, 1).encounters;
  offline::QuantizedModel model = testing::observation_network({48, 48}, 23);
  balance_clear_of_conflict(model, encounters);
  const testing::TestBlob blob = testing::make_blob(model, horizon);
  const mlp::KernelOps& kernel = testing::best_kernel();
  const offline::PolicyFactory factory =
      offline::blob_policy(blob.bytes, blob.key.public_key, kernel);
  const std::unique_ptr<offline::Policy> policy = factory();
  ASSERT_EQ(policy->lookahead_s(), horizon);
  std::vector<offline::ActionTrace> evaluated;
  offline::FlyOptions options;
  options.threads = 1;
  offline::fly_encounters(encounters, factory, options, &evaluated);

  std::vector<std::byte> arena(config::kArenaBytes);
  auto core = std::make_unique<FlightCore>();
  CoreConfig config;
  config.timing = TimingMode::kSync;
  ASSERT_EQ(core->configure(config), CoreStatus::kOk);
  ASSERT_EQ(core->load_blob(blob.bytes, blob.trusted, kernel, arena), blob::BlobStatus::kOk);

  const offline::DynamicsConfig dynamics;
  harness::InputSender sender;
  std::uint32_t cycle = 0;
  std::uint8_t sequence = 0;  // one tracker across encounters: the sequence runs on
  std::size_t cycles = 0;
  std::size_t alerts = 0;
  std::size_t moved = 0;  // cycles whose advisory is not the one of the row "now" alone
  std::array<bool, advisory::kActionCount> seen{};
  for (std::size_t e = 0; e < encounters.size(); ++e) {
    const offline::Encounter& encounter = encounters[e];
    offline::EncounterRun run(encounter, dynamics);
    bool first = true;
    while (!run.done()) {
      // The rows now and ahead, and per action the worst of them: what the core reports.
      std::array<float, config::kMaxRowsPerIntruder * obs::kFeatureCount> observations{};
      run.observe(observations, horizon);
      std::array<std::uint8_t, config::kMaxRowsPerIntruder> row_actions{};
      std::array<float, config::kMaxRowsPerIntruder * advisory::kActionCount> row_q{};
      policy->decide(observations, rows, row_actions,
                     std::span(row_q).first(rows * advisory::kActionCount));
      std::array<float, advisory::kActionCount> expected_q{};
      for (std::size_t a = 0; a < advisory::kActionCount; ++a) {
        expected_q[a] = row_q[a];
        for (std::size_t r = 1; r < rows; ++r) {
          expected_q[a] = std::min(expected_q[a], row_q[r * advisory::kActionCount + a]);
        }
      }
      const std::uint32_t t = run.state().time_s;
      ASSERT_LT(t, evaluated[e].size());

      EXPECT_EQ(core->on_frame(sender.ownship(run.ownship_bus())), FrameResult::kAccepted);
      for (const can::Frame& f : sender.track(0, sequence, run.intruder_bus())) {
        EXPECT_EQ(core->on_frame(f), FrameResult::kAccepted);
      }
      sequence = static_cast<std::uint8_t>((sequence + 1) % can::kSequenceModulo);
      ASSERT_EQ(core->on_frame(sender.sync(++cycle, first)), FrameResult::kRunCycle);
      first = false;
      const std::span<const can::Frame> advisory = core->run_cycle();
      std::vector<can::Frame> frames(advisory.begin(), advisory.end());
      const std::span<const can::Frame> status = core->close_cycle(1);
      frames.insert(frames.end(), status.begin(), status.end());
      const testing::Outputs out = testing::decode_outputs(frames);

      ASSERT_EQ(out.advisories.size(), 1U) << "encounter " << encounter.id;
      const std::uint8_t action = out.advisories[0].action;
      ASSERT_EQ(action, evaluated[e][t]) << "encounter " << encounter.id << " at " << t << " s";
      if (rows == 1) {
        ASSERT_EQ(action, row_actions[0]);
      }
      moved += action != row_actions[0] ? 1 : 0;
      ASSERT_EQ(out.qvalues.size(), advisory::kActionCount);
      for (std::size_t a = 0; a < advisory::kActionCount; ++a) {
        EXPECT_NEAR(out.qvalues[a].q, expected_q[a], can::kQStep / 2);
      }
      EXPECT_EQ(out.status.mode, can::Mode::kArmed);
      seen[action] = true;
      alerts += action != advisory::kClearOfConflict ? 1 : 0;
      ++cycles;
      run.step(action);
    }
  }
  EXPECT_EQ(sender.encode_failures(), 0U);
  EXPECT_GT(cycles, 500U);
  EXPECT_GT(alerts, 0U) << "the comparison covers alerts, not only clear of conflict";
  EXPECT_LT(alerts, cycles) << "and clear of conflict, not only alerts";
  std::size_t distinct = 0;
  for (const bool s : seen) {
    distinct += s ? 1 : 0;
  }
  EXPECT_GE(distinct, 2U);
  if (rows > 1) {
    EXPECT_GT(moved, 0U) << "the look-ahead changes advisories here, on both sides";
  }
  ::testing::Test::RecordProperty("cycles", static_cast<int>(cycles));
  ::testing::Test::RecordProperty("alerts", static_cast<int>(alerts));
  ::testing::Test::RecordProperty("moved_by_lookahead", static_cast<int>(moved));
}

INSTANTIATE_TEST_SUITE_P(Lookahead, OfflineEquivalence, ::testing::Values(0, 10, 30),
                         [](const ::testing::TestParamInfo<std::uint8_t>& info) {
                           return "horizon" + std::to_string(info.param) + "s";
                         });

}  // namespace
}  // namespace acas::fc
