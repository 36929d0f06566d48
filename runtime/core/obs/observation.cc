#include "runtime/core/obs/observation.h"

#include <cmath>

namespace acas::obs {

namespace {

bool finite(float x) {
  return std::isfinite(x);
}

float round_to(float value, float step) {
  return std::nearbyint(value / step) * step;
}

float clamp(float x, float lo, float hi) {
  return x < lo ? lo : (x > hi ? hi : x);
}

// Unit vector of a horizontal velocity; due north when the speed is too small to have a
// direction (a hovering or stationary aircraft), so the frame stays defined.
struct Direction {
  float north;
  float east;
};
Direction direction_of(float vn, float ve, float speed) {
  if (speed < kMinSpeedFtS) {
    return {1.0F, 0.0F};
  }
  return {vn / speed, ve / speed};
}

}  // namespace

// The ranges put the network's resolution where collisions are decided: a miss distance of
// 500 ft against one of 1500 ft must be a clear difference in the normalised input (and in int8
// steps), so hmd, vmd and tau clamp well before their physical limits; beyond them nothing is a
// threat.
const std::array<FeatureSpec, kFeatureCount> kFeatureSpecs = {{
    {"rel_x", "ft", -20000.0F, 20000.0F},
    {"rel_y", "ft", -20000.0F, 20000.0F},
    {"rel_z", "ft", -2000.0F, 2000.0F},
    {"rel_vx", "ft/s", -1000.0F, 1000.0F},
    {"rel_vy", "ft/s", -1000.0F, 1000.0F},
    {"rel_vz", "ft/s", -60.0F, 60.0F},
    {"range", "ft", 0.0F, 20000.0F},
    {"sin_bearing", "1", -1.0F, 1.0F},
    {"cos_bearing", "1", -1.0F, 1.0F},
    {"sin_rel_heading", "1", -1.0F, 1.0F},
    {"cos_rel_heading", "1", -1.0F, 1.0F},
    {"own_speed", "ft/s", 0.0F, 600.0F},
    {"intruder_speed", "ft/s", 0.0F, 600.0F},
    {"own_vz", "ft/s", -50.0F, 50.0F},
    {"intruder_vz", "ft/s", -50.0F, 50.0F},
    {"tau", "s", 0.0F, 60.0F},
    {"hmd", "ft", 0.0F, 5000.0F},
    {"vmd", "ft", -1000.0F, 1000.0F},
    {"prev_climb", "1", 0.0F, 1.0F},
    {"prev_vertical_clear", "1", 0.0F, 1.0F},
    {"prev_descend", "1", 0.0F, 1.0F},
    {"prev_left", "1", 0.0F, 1.0F},
    {"prev_horizontal_clear", "1", 0.0F, 1.0F},
    {"prev_right", "1", 0.0F, 1.0F},
    {"alert_seconds", "s", 0.0F, 60.0F},
}};

const char* to_string(ObsStatus status) {
  switch (status) {
    case ObsStatus::kOk:
      return "ok";
    case ObsStatus::kNonFinite:
      return "non-finite field";
    case ObsStatus::kOutOfRange:
      return "field out of range";
  }
  return "unknown";
}

OwnshipState to_bus(const OwnshipState& state) {
  return {round_to(state.vel_north, kVelocityStepFtS), round_to(state.vel_east, kVelocityStepFtS),
          round_to(state.vel_up, kVelocityStepFtS)};
}

IntruderTrack to_bus(const IntruderTrack& track) {
  return {round_to(track.rel_north, kPositionStepFt), round_to(track.rel_east, kPositionStepFt),
          round_to(track.rel_up, kPositionStepFt),    round_to(track.vel_north, kVelocityStepFtS),
          round_to(track.vel_east, kVelocityStepFtS), round_to(track.vel_up, kVelocityStepFtS)};
}

ObsStatus build_observation(const OwnshipState& own, const IntruderTrack& intruder,
                            const advisory::AdvisoryState& advisory, std::span<float> out) {
  const float velocities[] = {own.vel_north,      own.vel_east,      own.vel_up,
                              intruder.vel_north, intruder.vel_east, intruder.vel_up};
  const float positions[] = {intruder.rel_north, intruder.rel_east, intruder.rel_up};
  for (const float v : velocities) {
    if (!finite(v)) {
      return ObsStatus::kNonFinite;
    }
    if (std::fabs(v) > kMaxAbsVelocityFtS) {
      return ObsStatus::kOutOfRange;
    }
  }
  for (const float p : positions) {
    if (!finite(p)) {
      return ObsStatus::kNonFinite;
    }
    if (std::fabs(p) > kMaxAbsPositionFt) {
      return ObsStatus::kOutOfRange;
    }
  }
  if (out.size() < kFeatureCount) {
    return ObsStatus::kOutOfRange;
  }

  const float own_speed = std::sqrt(own.vel_north * own.vel_north + own.vel_east * own.vel_east);
  const float intruder_speed =
      std::sqrt(intruder.vel_north * intruder.vel_north + intruder.vel_east * intruder.vel_east);
  const Direction ahead = direction_of(own.vel_north, own.vel_east, own_speed);
  const Direction track = direction_of(intruder.vel_north, intruder.vel_east, intruder_speed);

  // Ownship track frame: x ahead, y to the right (east of a northbound track).
  const float dn = intruder.rel_north;
  const float de = intruder.rel_east;
  const float x = dn * ahead.north + de * ahead.east;
  const float y = de * ahead.north - dn * ahead.east;
  const float rvn = intruder.vel_north - own.vel_north;
  const float rve = intruder.vel_east - own.vel_east;
  const float vx = rvn * ahead.north + rve * ahead.east;
  const float vy = rve * ahead.north - rvn * ahead.east;
  const float vz = intruder.vel_up - own.vel_up;
  const float range = std::sqrt(x * x + y * y);

  // Closest approach of straight-line motion; with no relative motion the geometry never
  // changes, so now is the closest point.
  const float closing = vx * vx + vy * vy;
  float tau = 0.0F;
  if (closing >= kMinSpeedFtS * kMinSpeedFtS) {
    tau = clamp(-(x * vx + y * vy) / closing, 0.0F, kMaxTauS);
  }
  const float mx = x + vx * tau;
  const float my = y + vy * tau;

  const std::uint8_t previous = advisory.previous_action();
  const auto vertical = static_cast<unsigned>(advisory::vertical_of(previous));
  const auto horizontal = static_cast<unsigned>(advisory::horizontal_of(previous));

  out[kRelX] = x;
  out[kRelY] = y;
  out[kRelZ] = intruder.rel_up;
  out[kRelVx] = vx;
  out[kRelVy] = vy;
  out[kRelVz] = vz;
  out[kRange] = range;
  out[kSinBearing] = range > 0.0F ? y / range : 0.0F;
  out[kCosBearing] = range > 0.0F ? x / range : 1.0F;
  out[kSinRelHeading] = track.east * ahead.north - track.north * ahead.east;
  out[kCosRelHeading] = track.north * ahead.north + track.east * ahead.east;
  out[kOwnSpeed] = own_speed;
  out[kIntruderSpeed] = intruder_speed;
  out[kOwnVz] = own.vel_up;
  out[kIntruderVz] = intruder.vel_up;
  out[kTau] = tau;
  out[kHmd] = std::sqrt(mx * mx + my * my);
  out[kVmd] = intruder.rel_up + vz * tau;
  for (unsigned i = 0; i < 3; ++i) {
    out[kPrevClimb + i] = i == vertical ? 1.0F : 0.0F;
    out[kPrevLeft + i] = i == horizontal ? 1.0F : 0.0F;
  }
  out[kAlertSeconds] = static_cast<float>(advisory.alert_seconds());
  return ObsStatus::kOk;
}

}  // namespace acas::obs
