// The flight core in-process, fed frames built by the codec: it arms only with a verified blob,
// never advises from invalid data, always sends its heartbeat, numbers its cycles as the contract
// says, and its advisories and Q-values are the engine's under the multi-threat rule.
#include "runtime/core/fc/flight_core.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "offline/export/blob_writer.h"
#include "runtime/core/can/codec.h"
#include "runtime/core/lookahead/lookahead.h"
#include "runtime/core/threat/multi_threat.h"
#include "tests/unit/runtime/core/fc/fc_test_support.h"
#include "tools/harness/random_network.h"

namespace acas::fc {
namespace {

using can::Mode;
using can::StatusReason;
using harness::InputSender;
using testing::Outputs;

class FlightCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = testing::observation_network({32, 32}, 5);
    blob_ = testing::make_blob(model_);
    arena_.resize(config::kArenaBytes);
    core_ = std::make_unique<FlightCore>();
    configure(TimingMode::kSync);
  }

  void configure(TimingMode timing, std::uint32_t coast = 2, std::uint32_t hold = 3) {
    CoreConfig config;
    config.timing = timing;
    config.tracks.coast_cycles = coast;
    config.degraded_hold_cycles = hold;
    ASSERT_EQ(core_->configure(config), CoreStatus::kOk);
  }
  blob::BlobStatus load(const std::vector<std::uint8_t>& bytes) {
    return core_->load_blob(bytes, blob_.trusted, testing::best_kernel(), arena_);
  }

  FrameResult feed(const can::Frame& frame) { return core_->on_frame(frame); }
  void feed_track(std::uint8_t id, const obs::IntruderTrack& track) {
    for (const can::Frame& f : sender_.track(id, next_sequence(id), track)) {
      EXPECT_EQ(feed(f), FrameResult::kAccepted);
    }
  }
  std::uint8_t next_sequence(std::uint8_t id) {
    std::uint8_t& s = sequences_[id];
    const std::uint8_t now = s;
    s = static_cast<std::uint8_t>((s + 1) % can::kSequenceModulo);
    return now;
  }

  // One whole cycle as the platform runs it: advisory frames, then the status pages.
  Outputs cycle(std::uint32_t compute_us = 100) {
    std::vector<can::Frame> frames;
    const std::span<const can::Frame> advisory = core_->run_cycle();
    frames.assign(advisory.begin(), advisory.end());
    const std::span<const can::Frame> status = core_->close_cycle(compute_us);
    frames.insert(frames.end(), status.begin(), status.end());
    return testing::decode_outputs(frames);
  }
  // Sync mode: ownship and tracks, then SYNC(k), then the cycle.
  Outputs sync_cycle(std::uint32_t k, bool reset = false) {
    EXPECT_EQ(feed(sender_.sync(k, reset)), FrameResult::kRunCycle);
    return cycle();
  }
  void armed_with_ownship() {
    ASSERT_EQ(load(blob_.bytes), blob::BlobStatus::kOk);
    feed(sender_.ownship(testing::cruising_ownship()));
  }

  offline::QuantizedModel model_;
  testing::TestBlob blob_;
  std::vector<std::byte> arena_;
  std::unique_ptr<FlightCore> core_;
  InputSender sender_;
  std::array<std::uint8_t, 256> sequences_{};
};

std::uint16_t count_of(const can::StatusReport& report, can::FrameCounter counter) {
  return report.frames[static_cast<std::size_t>(counter)];
}

void expect_heartbeat(const Outputs& out) {
  ASSERT_EQ(out.status_pages.size(), can::kStatusPageCount);
  for (std::uint8_t p = 0; p < can::kStatusPageCount; ++p) {
    EXPECT_EQ(out.status_pages[p], p);
  }
}

TEST_F(FlightCoreTest, StartsInInitAndHeartbeatsWithoutABlob) {
  EXPECT_EQ(core_->status().mode, Mode::kInit);
  EXPECT_EQ(core_->status().reason, StatusReason::kStarting);
  const Outputs out = sync_cycle(1);
  EXPECT_TRUE(out.advisories.empty());
  expect_heartbeat(out);
  EXPECT_EQ(out.status.mode, Mode::kInit);
  EXPECT_EQ(out.status.reason, StatusReason::kStarting);
}

TEST_F(FlightCoreTest, ArmsOnlyWithAVerifiedBlob) {
  armed_with_ownship();
  EXPECT_TRUE(core_->armed());
  feed_track(1, testing::head_on_intruder());
  const Outputs out = sync_cycle(1);
  EXPECT_EQ(out.status.mode, Mode::kArmed);
  EXPECT_EQ(out.status.reason, StatusReason::kNone);
  EXPECT_EQ(out.status.blob_status, blob::BlobStatus::kOk);
  EXPECT_EQ(out.status.kernel, testing::best_kernel().id);
  blob::BlobInfo info;
  ASSERT_EQ(blob::peek(blob_.bytes, &info), blob::BlobStatus::kOk);
  const std::uint32_t digest_prefix = std::uint32_t{info.digest[0]} << 24U |
                                      std::uint32_t{info.digest[1]} << 16U |
                                      std::uint32_t{info.digest[2]} << 8U | info.digest[3];
  EXPECT_EQ(out.status.blob_id, digest_prefix);
  ASSERT_EQ(out.advisories.size(), 1U);
  EXPECT_EQ(out.qvalues.size(), advisory::kActionCount);
}

TEST_F(FlightCoreTest, AOneBitFlippedBlobIsAFaultWithItsReasonAndNeverAdvises) {
  std::vector<std::uint8_t> flipped = blob_.bytes;
  flipped[flipped.size() / 2] ^= 0x04U;
  const blob::BlobStatus status = load(flipped);
  ASSERT_NE(status, blob::BlobStatus::kOk);
  EXPECT_FALSE(core_->armed());
  feed(sender_.ownship(testing::cruising_ownship()));
  for (std::uint32_t k = 1; k <= 5; ++k) {
    feed(sender_.ownship(testing::cruising_ownship()));
    feed_track(1, testing::head_on_intruder(8000.0F - 400.0F * static_cast<float>(k)));
    const Outputs out = sync_cycle(k);
    EXPECT_TRUE(out.advisories.empty());
    EXPECT_TRUE(out.qvalues.empty());
    expect_heartbeat(out);
    EXPECT_EQ(out.status.mode, Mode::kFault);
    EXPECT_EQ(out.status.reason, StatusReason::kBlobRejected);
    EXPECT_EQ(out.status.blob_status, status);
    EXPECT_EQ(out.status.blob_id, 0U);
  }
}

TEST_F(FlightCoreTest, AFailedLoadDisarmsAndAGoodOneRecovers) {
  armed_with_ownship();
  std::vector<std::uint8_t> flipped = blob_.bytes;
  flipped[100] ^= 0x80U;
  EXPECT_NE(load(flipped), blob::BlobStatus::kOk);
  EXPECT_FALSE(core_->armed());
  EXPECT_EQ(core_->status().mode, Mode::kFault);
  EXPECT_EQ(load(blob_.bytes), blob::BlobStatus::kOk);
  feed(sender_.ownship(testing::cruising_ownship()));
  EXPECT_EQ(sync_cycle(1).status.mode, Mode::kArmed);
}

TEST_F(FlightCoreTest, ABlobSignedByAnotherKeyIsRejected) {
  testing::TestBlob other = testing::make_blob(model_);
  EXPECT_EQ(load(other.bytes), blob::BlobStatus::kUntrustedKey);
  EXPECT_EQ(core_->status().reason, StatusReason::kBlobRejected);
  EXPECT_EQ(core_->status().blob_status, blob::BlobStatus::kUntrustedKey);
}

TEST_F(FlightCoreTest, ANetworkOutsideTheObservationContractIsRejected) {
  offline::QuantizedModel narrow = harness::random_network({5, 8, 9}, 3);
  narrow.observation_version = obs::kObservationVersion;
  offline::BlobContents contents;
  contents.model = &narrow;
  contents.golden_inputs.assign(5, 0.5F);
  contents.manifest_json = "{}";
  const std::vector<std::uint8_t> bytes = offline::write_blob(contents, blob_.key);
  EXPECT_EQ(load(bytes), blob::BlobStatus::kObservationMismatch);
  EXPECT_FALSE(core_->armed());
}

TEST_F(FlightCoreTest, NoBlobFileIsAFaultUntilABlobArrives) {
  core_->blob_missing();
  EXPECT_EQ(sync_cycle(1).status.reason, StatusReason::kNoBlob);
  EXPECT_EQ(core_->status().mode, Mode::kFault);
  core_->blob_refused(blob::BlobStatus::kSizeMismatch);
  EXPECT_EQ(core_->status().blob_status, blob::BlobStatus::kSizeMismatch);
  armed_with_ownship();
  EXPECT_EQ(sync_cycle(2).status.mode, Mode::kArmed);
  core_->blob_missing();  // a retry that finds no file does not disarm a flying unit
  EXPECT_TRUE(core_->armed());
}

TEST_F(FlightCoreTest, NoAdvisoryWithoutValidOwnshipState) {
  ASSERT_EQ(load(blob_.bytes), blob::BlobStatus::kOk);
  feed_track(1, testing::head_on_intruder());
  Outputs out = sync_cycle(1);
  EXPECT_TRUE(out.advisories.empty());
  EXPECT_EQ(out.status.mode, Mode::kDegraded);
  EXPECT_EQ(out.status.reason, StatusReason::kNoOwnship);
  EXPECT_EQ(out.status.active_tracks, 1);

  feed(sender_.ownship(testing::cruising_ownship(), false));
  feed_track(1, testing::head_on_intruder());
  out = sync_cycle(2);
  EXPECT_TRUE(out.advisories.empty());
  EXPECT_EQ(out.status.reason, StatusReason::kOwnshipInvalid);

  feed(sender_.ownship(testing::cruising_ownship()));
  feed_track(1, testing::head_on_intruder());
  out = sync_cycle(3);
  ASSERT_EQ(out.advisories.size(), 1U);
  EXPECT_EQ(out.status.mode, Mode::kArmed);
}

TEST_F(FlightCoreTest, StaleOwnshipStateStopsTheAdvisories) {
  armed_with_ownship();  // max age 1: usable in this cycle and the next
  EXPECT_EQ(sync_cycle(1).advisories.size(), 1U);
  EXPECT_EQ(sync_cycle(2).advisories.size(), 1U);
  const Outputs out = sync_cycle(3);
  EXPECT_TRUE(out.advisories.empty());
  EXPECT_EQ(out.status.reason, StatusReason::kNoOwnship);
}

TEST_F(FlightCoreTest, NoTracksMeansClearOfConflictAndNoQValues) {
  armed_with_ownship();
  const Outputs out = sync_cycle(1);
  ASSERT_EQ(out.advisories.size(), 1U);
  EXPECT_EQ(out.advisories[0].action, advisory::kClearOfConflict);
  EXPECT_EQ(out.advisories[0].threat_id, can::kNoThreat);
  EXPECT_TRUE(out.qvalues.empty());
  EXPECT_EQ(out.status.active_tracks, 0);
}

TEST_F(FlightCoreTest, HeartbeatEveryCycleInEveryModeWithRollingCounters) {
  std::vector<std::uint8_t> counters;
  const auto collect = [&counters](std::span<const can::Frame> frames) {
    for (const can::Frame& f : frames) {
      can::StatusMsg m;
      ASSERT_EQ(can::decode(f, m), can::CodecStatus::kOk);
      counters.push_back(m.counter);
    }
  };
  configure(TimingMode::kRealtime);
  for (int k = 0; k < 3; ++k) {  // INIT
    core_->run_cycle();
    collect(core_->close_cycle(10));
  }
  core_->blob_missing();
  core_->run_cycle();
  collect(core_->close_cycle(10));  // FAULT
  armed_with_ownship();
  core_->run_cycle();
  collect(core_->close_cycle(10));  // ARMED
  collect(core_->heartbeat());      // between cycles (sync mode's idle heartbeat)
  ASSERT_EQ(counters.size(), 6U * can::kStatusPageCount);
  for (std::size_t i = 0; i < counters.size(); ++i) {
    EXPECT_EQ(counters[i], i % can::kCounterModulo);
  }
}

TEST_F(FlightCoreTest, SyncModeAnswersWithTheSyncCycle) {
  armed_with_ownship();
  for (const std::uint32_t k : {100U, 101U, 7U, 0xFFFFFFFFU}) {
    feed(sender_.ownship(testing::cruising_ownship()));
    feed_track(3, testing::head_on_intruder());
    const Outputs out = sync_cycle(k);
    ASSERT_EQ(out.advisories.size(), 1U);
    EXPECT_EQ(out.advisories[0].cycle, k);
    EXPECT_EQ(out.status.cycle, k);
    ASSERT_EQ(out.qvalues.size(), advisory::kActionCount);
    for (std::size_t a = 0; a < out.qvalues.size(); ++a) {
      EXPECT_EQ(out.qvalues[a].action, a);
      EXPECT_EQ(out.qvalues[a].cycle_low, k & 0xFFFFU);
    }
  }
  EXPECT_EQ(core_->last_cycle().cycle, 0xFFFFFFFFU);
}

TEST_F(FlightCoreTest, RealTimeModeCountsItsOwnCyclesAndIgnoresSync) {
  configure(TimingMode::kRealtime);
  armed_with_ownship();
  EXPECT_EQ(feed(sender_.sync(500)), FrameResult::kIgnored);
  for (std::uint32_t k = 1; k <= 3; ++k) {
    feed(sender_.ownship(testing::cruising_ownship()));
    const Outputs out = cycle();
    ASSERT_EQ(out.advisories.size(), 1U);
    EXPECT_EQ(out.advisories[0].cycle, k);
    EXPECT_EQ(out.status.cycle, k);
  }
}

TEST_F(FlightCoreTest, ResetStartsANewScenarioAsAFreshUnitWould) {
  // Scenario B after scenario A and a Reset must fly exactly like scenario B on a fresh core.
  const auto scenario_a = [this](std::uint32_t k) {
    feed(sender_.ownship({150.0F, 30.0F, 5.0F}));
    feed_track(9, testing::head_on_intruder(2000.0F + 50.0F * static_cast<float>(k), 40.0F));
    feed_track(12, testing::head_on_intruder(900.0F, -30.0F));
  };
  const auto scenario_b = [this](std::uint32_t k) {
    feed(sender_.ownship(testing::cruising_ownship()));
    feed_track(4, testing::head_on_intruder(6000.0F - 380.0F * static_cast<float>(k)));
  };
  armed_with_ownship();
  for (std::uint32_t k = 0; k < 6; ++k) {
    scenario_a(k);
    sync_cycle(k, k == 0);
  }
  std::vector<Outputs> after_reset;
  for (std::uint32_t k = 0; k < 15; ++k) {
    scenario_b(k);
    after_reset.push_back(sync_cycle(k, k == 0));
  }
  configure(TimingMode::kSync);  // a fresh unit (the engine stays armed)
  for (std::uint32_t k = 0; k < 15; ++k) {
    scenario_b(k);
    const Outputs fresh = sync_cycle(k, k == 0);
    ASSERT_EQ(fresh.advisories.size(), 1U);
    ASSERT_EQ(after_reset[k].advisories.size(), 1U);
    EXPECT_EQ(fresh.advisories[0].action, after_reset[k].advisories[0].action) << "cycle " << k;
    EXPECT_EQ(after_reset[k].status.active_tracks, 1) << "scenario A's tracks are gone";
    for (std::size_t a = 0; a < fresh.qvalues.size(); ++a) {
      EXPECT_EQ(fresh.qvalues[a].q, after_reset[k].qvalues[a].q) << "cycle " << k;
    }
  }
}

// The core's answer for the given threats against the engine run directly on the same
// observations, under the multi-threat rule.
// Without a look-ahead, one row per track; with one, each track's rows now and ahead
// (runtime/core/lookahead), all under the one rule, and the threat named is the track of the row.
TEST_F(FlightCoreTest, AdvisoryAndQValuesAreTheEnginesUnderTheMultiThreatRule) {
  mlp::Engine engine;
  std::vector<std::byte> arena(config::kArenaBytes);
  ASSERT_EQ(engine.init(model_.view(), testing::best_kernel(), arena), mlp::EngineStatus::kOk);
  const std::vector<std::pair<std::uint8_t, obs::IntruderTrack>> threats = {
      {30, testing::head_on_intruder(4000.0F, 100.0F)},
      {2, {-3000.0F, 2500.0F, -50.0F, 120.0F, -90.0F, 8.0F}},
      {17, testing::head_on_intruder(1500.0F, -20.0F)}};
  // The core batches its tracks by id: 2, 17, 30.
  const std::array<std::size_t, 3> order = {1, 2, 0};
  for (const std::uint8_t horizon : {0, 20}) {
    blob_ = testing::make_blob(model_, horizon);
    configure(TimingMode::kSync);
    armed_with_ownship();
    const std::size_t per_track = lookahead::rows_per_intruder(horizon);
    const std::size_t rows = 3 * per_track;
    advisory::AdvisoryState state;
    std::size_t alerts = 0;
    std::size_t ahead_named = 0;  // cycles whose deciding row is a track's row ahead
    for (std::uint32_t k = 1; k <= 20; ++k) {
      feed(sender_.ownship(testing::cruising_ownship()));
      for (std::size_t i = 0; i < threats.size(); ++i) {
        obs::IntruderTrack t = threats[i].second;
        t.rel_north -= 200.0F * static_cast<float>(k);
        feed_track(threats[i].first, t);
      }
      std::vector<float> observations(rows * obs::kFeatureCount);
      for (std::size_t r = 0; r < 3; ++r) {
        obs::IntruderTrack t = threats[order[r]].second;
        t.rel_north -= 200.0F * static_cast<float>(k);
        const std::size_t floats = per_track * obs::kFeatureCount;
        ASSERT_EQ(
            lookahead::build_rows(obs::to_bus(testing::cruising_ownship()), obs::to_bus(t), state,
                                  horizon, std::span(observations).subspan(r * floats, floats)),
            obs::ObsStatus::kOk);
      }
      std::vector<float> q(rows * advisory::kActionCount);
      ASSERT_EQ(engine.infer(observations, rows, q), mlp::EngineStatus::kOk);
      threat::Choice choice;
      std::array<float, advisory::kActionCount> combined{};
      ASSERT_EQ(threat::choose(q, rows, engine.rule(), combined, choice),
                threat::ThreatStatus::kOk);
      state.update(choice.action);
      ahead_named += choice.threat % per_track == 1 ? 1 : 0;

      const Outputs out = sync_cycle(k, k == 1);
      ASSERT_EQ(out.advisories.size(), 1U);
      EXPECT_EQ(out.advisories[0].action, choice.action) << "cycle " << k;
      EXPECT_EQ(out.advisories[0].threat_id, threats[order[choice.threat / per_track]].first);
      EXPECT_EQ(out.status.active_tracks, 3);
      ASSERT_EQ(out.qvalues.size(), advisory::kActionCount);
      for (std::size_t a = 0; a < advisory::kActionCount; ++a) {
        EXPECT_NEAR(out.qvalues[a].q, combined[a], can::kQStep / 2) << "cycle " << k;
      }
      alerts += choice.action != advisory::kClearOfConflict ? 1 : 0;
    }
    EXPECT_EQ(core_->advisory_state().previous_action(), state.previous_action());
    EXPECT_EQ(core_->advisory_state().alert_seconds(), state.alert_seconds());
    if (horizon > 0) {
      EXPECT_GT(ahead_named, 0U) << "a row ahead decides some cycles";
    }
    ::testing::Test::RecordProperty("alerts_horizon" + std::to_string(horizon),
                                    static_cast<int>(alerts));
  }
}

TEST_F(FlightCoreTest, ADroppedTrackDegradesForTheHoldTimeAndTheUnitKeepsAdvising) {
  armed_with_ownship();  // coast 2, hold 3
  feed_track(6, testing::head_on_intruder());
  feed(sender_.ownship(testing::cruising_ownship()));
  EXPECT_EQ(sync_cycle(1).status.active_tracks, 1);
  std::vector<Outputs> outs;
  for (std::uint32_t k = 2; k <= 8; ++k) {
    feed(sender_.ownship(testing::cruising_ownship()));
    outs.push_back(sync_cycle(k));
  }
  // Cycles 2, 3: coasting; 4: dropped; 4, 5, 6: DEGRADED; 7, 8: ARMED again.
  EXPECT_EQ(outs[0].status.active_tracks, 1);
  EXPECT_EQ(outs[1].status.active_tracks, 1);
  EXPECT_EQ(outs[1].status.mode, Mode::kArmed);
  for (std::size_t i = 2; i <= 4; ++i) {
    EXPECT_EQ(outs[i].status.mode, Mode::kDegraded) << "cycle " << i + 2;
    EXPECT_EQ(outs[i].status.reason, StatusReason::kTrackDropped);
    EXPECT_EQ(outs[i].status.active_tracks, 0);
    EXPECT_EQ(outs[i].status.tracks_dropped, 1);
    ASSERT_EQ(outs[i].advisories.size(), 1U) << "degraded, still advising";
    EXPECT_EQ(outs[i].advisories[0].action, advisory::kClearOfConflict);
  }
  EXPECT_EQ(outs[5].status.mode, Mode::kArmed);
  EXPECT_EQ(outs[6].status.mode, Mode::kArmed);
  for (const Outputs& out : outs) {
    expect_heartbeat(out);
  }
}

TEST_F(FlightCoreTest, BadFramesAreCountedByReasonAndIgnored) {
  armed_with_ownship();
  const can::Frame good = sender_.ownship(testing::cruising_ownship());
  can::Frame corrupted = good;
  corrupted.data[3] ^= 0x01U;
  EXPECT_EQ(feed(corrupted), FrameResult::kRejected);
  EXPECT_EQ(feed(good), FrameResult::kAccepted) << "the corrupted copy did not move the check";
  EXPECT_EQ(feed(good), FrameResult::kRejected);  // the same counter again
  can::Frame looped = can::Frame{};
  ASSERT_EQ(can::encode(can::make_advisory(1, 0, 3), looped), can::CodecStatus::kOk);
  EXPECT_EQ(feed(looped), FrameResult::kRejected);
  const Outputs out = sync_cycle(1);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kRejectedCrc), 1);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kRejectedCounter), 1);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kRejectedUnknownId), 1);
  EXPECT_EQ(out.status.mode, Mode::kArmed) << "the corrupted ownship state was not used";
}

TEST_F(FlightCoreTest, PlatformHealthIsReportedAndDegradesWhenItMust) {
  armed_with_ownship();
  PlatformHealth health;
  health.link_up = false;
  core_->set_platform_health(health);
  Outputs out = sync_cycle(1);
  EXPECT_TRUE(out.advisories.empty()) << "nothing is advised on a link that is down";
  EXPECT_EQ(out.status.reason, StatusReason::kInterfaceDown);

  health.link_up = true;
  health.bus_errors = 4;
  health.tx_failures = 8;
  health.rejected_format = 2;
  health.rejected_unknown_id = 3;
  core_->set_platform_health(health);
  core_->link_restored();
  feed(sender_.ownship(testing::cruising_ownship()));
  out = sync_cycle(2);
  EXPECT_EQ(out.advisories.size(), 1U);
  EXPECT_EQ(out.status.reason, StatusReason::kBusError);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kBusErrors), 4);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kTxFailures), 8);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kRejectedFormat), 2);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kRejectedUnknownId), 3);

  configure(TimingMode::kRealtime, 2, 1);
  feed(sender_.ownship(testing::cruising_ownship()));
  health = PlatformHealth{};
  health.cycle_slips = 2;
  core_->set_platform_health(health);
  out = cycle();
  EXPECT_EQ(out.status.reason, StatusReason::kCycleSlip);
  EXPECT_EQ(out.status.cycle_slips, 2U);
  EXPECT_EQ(out.advisories.size(), 1U);
  feed(sender_.ownship(testing::cruising_ownship()));
  EXPECT_EQ(cycle().status.mode, Mode::kArmed) << "hold of one cycle";
}

TEST_F(FlightCoreTest, AFullTrackTableDegrades) {
  armed_with_ownship();
  for (std::uint8_t id = 0; id <= config::kMaxIntruders; ++id) {
    for (const can::Frame& f : sender_.track(id, 0, testing::head_on_intruder())) {
      feed(f);
    }
  }
  const Outputs out = sync_cycle(1);
  EXPECT_EQ(out.status.reason, StatusReason::kTrackTableFull);
  EXPECT_EQ(out.status.active_tracks, config::kMaxIntruders);
  EXPECT_EQ(count_of(out.status, can::FrameCounter::kRejectedCapacity), 3);
  ASSERT_EQ(out.advisories.size(), 1U);
  EXPECT_EQ(out.qvalues.size(), advisory::kActionCount);
}

TEST_F(FlightCoreTest, CycleTimesAreTheLastAndTheLargest) {
  configure(TimingMode::kRealtime);
  core_->run_cycle();
  EXPECT_EQ(testing::decode_outputs(core_->close_cycle(1234)).status.last_cycle_us, 1234U);
  core_->run_cycle();
  const Outputs out = testing::decode_outputs(core_->close_cycle(500));
  EXPECT_EQ(out.status.last_cycle_us, 500U);
  EXPECT_EQ(out.status.max_cycle_us, 1234U);
  core_->run_cycle();
  EXPECT_EQ(testing::decode_outputs(core_->close_cycle(UINT32_MAX)).status.max_cycle_us,
            can::kMaxCycleTimeUs);
}

TEST_F(FlightCoreTest, ConfigurationOutOfRangeIsRefused) {
  CoreConfig config;
  config.degraded_hold_cycles = 0;
  EXPECT_EQ(core_->configure(config), CoreStatus::kBadConfig);
  config = CoreConfig{};
  config.ownship_max_age_cycles = kMaxOwnshipAgeCycles + 1;
  EXPECT_EQ(core_->configure(config), CoreStatus::kBadConfig);
  config = CoreConfig{};
  config.tracks.coast_cycles = tracks::kMaxCoastCycles + 1;
  EXPECT_EQ(core_->configure(config), CoreStatus::kBadConfig);
  TimingMode mode = TimingMode::kRealtime;
  EXPECT_TRUE(parse_timing_mode("sync", &mode));
  EXPECT_EQ(mode, TimingMode::kSync);
  EXPECT_FALSE(parse_timing_mode("fast", &mode));
}

}  // namespace
}  // namespace acas::fc
