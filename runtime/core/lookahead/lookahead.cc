#include "runtime/core/lookahead/lookahead.h"

#include <algorithm>

namespace acas::lookahead {

namespace {

float ahead(float position, float relative_velocity, float horizon_s) {
  const float p = position + relative_velocity * horizon_s;
  // NaN passes through: build_observation refuses it for the row as it is now already.
  return std::clamp(p, -obs::kMaxAbsPositionFt, obs::kMaxAbsPositionFt);
}

}  // namespace

obs::IntruderTrack project(const obs::OwnshipState& own, const obs::IntruderTrack& track,
                           std::uint8_t horizon_s) {
  const auto h = static_cast<float>(horizon_s);
  obs::IntruderTrack t = track;
  t.rel_north = ahead(track.rel_north, track.vel_north - own.vel_north, h);
  t.rel_east = ahead(track.rel_east, track.vel_east - own.vel_east, h);
  t.rel_up = ahead(track.rel_up, track.vel_up - own.vel_up, h);
  return t;
}

obs::ObsStatus build_rows(const obs::OwnshipState& own, const obs::IntruderTrack& track,
                          const advisory::AdvisoryState& advisory, std::uint8_t horizon_s,
                          std::span<float> out) {
  const std::size_t rows = rows_per_intruder(horizon_s);
  if (horizon_s > kMaxHorizonS || out.size() < rows * obs::kFeatureCount) {
    return obs::ObsStatus::kOutOfRange;
  }
  const obs::ObsStatus now = obs::build_observation(own, track, advisory, out);
  if (now != obs::ObsStatus::kOk || rows == 1) {
    return now;
  }
  return obs::build_observation(own, project(own, track, horizon_s), advisory,
                                out.subspan(obs::kFeatureCount));
}

}  // namespace acas::lookahead
