// The look-ahead's rows (runtime/core/lookahead): the projection on hand-computed geometries, the
// rows it writes against the observation builder's own, and its refusals.
#include "runtime/core/lookahead/lookahead.h"

#include <gtest/gtest.h>

#include <array>
#include <limits>

namespace acas::lookahead {
namespace {

using obs::IntruderTrack;
using obs::kFeatureCount;
using obs::ObsStatus;
using obs::OwnshipState;

constexpr std::size_t kTwoRows = config::kMaxRowsPerIntruder * kFeatureCount;

TEST(Lookahead, ProjectsTheRelativePositionAlongTheRelativeVelocity) {
  // Ownship east at 200 ft/s climbing 10; the intruder 10,000 ft east, 300 ft above, west at
  // 300 ft/s and descending 5 ft/s: closing at 500 ft/s, converging 15 ft/s in altitude.
  const OwnshipState own{0.0F, 200.0F, 10.0F};
  const IntruderTrack now{100.0F, 10000.0F, 300.0F, 0.0F, -300.0F, -5.0F};
  const IntruderTrack ahead = project(own, now, 12);
  EXPECT_EQ(ahead.rel_north, 100.0F);
  EXPECT_EQ(ahead.rel_east, 10000.0F - 500.0F * 12.0F);
  EXPECT_EQ(ahead.rel_up, 300.0F - 15.0F * 12.0F);
  EXPECT_EQ(ahead.vel_north, now.vel_north);
  EXPECT_EQ(ahead.vel_east, now.vel_east);
  EXPECT_EQ(ahead.vel_up, now.vel_up);
  const IntruderTrack same = project(own, now, 0);
  EXPECT_EQ(same.rel_east, now.rel_east);
}

TEST(Lookahead, ClampsAProjectionBeyondTheObservationsRange) {
  const OwnshipState own{0.0F, 0.0F, 0.0F};
  const IntruderTrack far{-obs::kMaxAbsPositionFt,  0.0F, 0.0F,
                          -obs::kMaxAbsVelocityFtS, 0.0F, 0.0F};
  const IntruderTrack ahead = project(own, far, kMaxHorizonS);
  EXPECT_EQ(ahead.rel_north, -obs::kMaxAbsPositionFt);
  std::array<float, kTwoRows> rows{};
  EXPECT_EQ(build_rows(own, far, {}, kMaxHorizonS, rows), ObsStatus::kOk)
      << "a track valid now is never refused for where it is heading";
}

TEST(Lookahead, RowsAreTheObservationsNowAndAhead) {
  const OwnshipState own{180.0F, 20.0F, -4.0F};
  const IntruderTrack track{6000.0F, -2500.0F, 150.0F, -150.0F, 90.0F, 8.0F};
  advisory::AdvisoryState advisory;
  advisory.update(1);  // CLIMB-CLEAR: the one-hots and the alert time must be the same in both
  std::array<float, kFeatureCount> now{};
  std::array<float, kFeatureCount> ahead{};
  ASSERT_EQ(obs::build_observation(own, track, advisory, now), ObsStatus::kOk);
  ASSERT_EQ(obs::build_observation(own, project(own, track, 20), advisory, ahead), ObsStatus::kOk);

  std::array<float, kTwoRows> rows{};
  rows.fill(-1.0F);
  ASSERT_EQ(build_rows(own, track, advisory, 0, rows), ObsStatus::kOk);
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    EXPECT_EQ(rows[f], now[f]) << f;
    EXPECT_EQ(rows[kFeatureCount + f], -1.0F) << "no second row without a horizon";
  }
  ASSERT_EQ(build_rows(own, track, advisory, 20, rows), ObsStatus::kOk);
  for (std::size_t f = 0; f < kFeatureCount; ++f) {
    EXPECT_EQ(rows[f], now[f]) << f;
    EXPECT_EQ(rows[kFeatureCount + f], ahead[f]) << f;
  }
  EXPECT_LT(rows[kFeatureCount + obs::kTau], rows[obs::kTau]) << "20 s closer to the approach";
}

TEST(Lookahead, RefusesWhatTheObservationBuilderRefusesAndBadArguments) {
  const OwnshipState own{200.0F, 0.0F, 0.0F};
  IntruderTrack track{8000.0F, 0.0F, 0.0F, -200.0F, 0.0F, 0.0F};
  std::array<float, kTwoRows> rows{};
  EXPECT_EQ(build_rows(own, track, {}, kMaxHorizonS + 1, rows), ObsStatus::kOutOfRange);
  EXPECT_EQ(build_rows(own, track, {}, 10, std::span(rows).first(kFeatureCount)),
            ObsStatus::kOutOfRange)
      << "two rows need room for two";
  EXPECT_EQ(build_rows(own, track, {}, 0, std::span(rows).first(kFeatureCount)), ObsStatus::kOk);
  track.vel_up = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(build_rows(own, track, {}, 10, rows), ObsStatus::kNonFinite);
  track.vel_up = 0.0F;
  track.rel_east = 2.0F * obs::kMaxAbsPositionFt;
  EXPECT_EQ(build_rows(own, track, {}, 10, rows), ObsStatus::kOutOfRange);
}

}  // namespace
}  // namespace acas::lookahead
