// The observation the network sees for one intruder: 25 features in physical units (schemas/
// observation.md is the contract; the model's input normalisation, carried in the blob, maps them
// onto the network's input range). This is the code that flies; the offline trainer and evaluator
// call it too, on states rounded to bus resolution first, so that what is trained and evaluated
// is what the flight computer computes from the same CAN frames.
//
// Determinism across CPUs: only +, -, *, / and sqrt (all correctly rounded in IEEE 754) on
// float, compiled with -ffp-contract=off; headings come from velocity components, so no libm
// transcendental is needed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/advisory/advisory_state.h"

namespace acas::obs {

// Recorded in the blob header; a model trained for another version is refused.
inline constexpr std::uint16_t kObservationVersion = 1;
inline constexpr std::size_t kFeatureCount = 25;

// Bus resolution: what CAN carries (schemas/acas.dbc uses the same steps). Powers of two, so
// every bus value is exact in float and rounding to the bus is exact too.
inline constexpr float kPositionStepFt = 1.0F;
inline constexpr float kVelocityStepFtS = 1.0F / 16.0F;

// Horizon of the time to closest approach: beyond it an encounter is not yet a threat.
inline constexpr float kMaxTauS = 120.0F;
// Below this speed a horizontal velocity has no usable direction (it counts as due north), and
// below this closing speed there is no relative motion (tau is 0). Public so that the verifier's
// interval copy of the builder (offline/verify/observation_bounds) branches where it does.
inline constexpr float kMinSpeedFtS = 1.0F;

// Ownship velocity, ft/s: north, east, up.
struct OwnshipState {
  float vel_north = 0.0F;
  float vel_east = 0.0F;
  float vel_up = 0.0F;
};

// One intruder track: position relative to the ownship (ft: north, east, up) and the intruder's
// own velocity (ft/s: north, east, up).
struct IntruderTrack {
  float rel_north = 0.0F;
  float rel_east = 0.0F;
  float rel_up = 0.0F;
  float vel_north = 0.0F;
  float vel_east = 0.0F;
  float vel_up = 0.0F;
};

enum class ObsStatus : std::uint8_t {
  kOk,
  kNonFinite,   // a NaN or infinite field
  kOutOfRange,  // a field beyond the limits of schemas/observation.md
};
const char* to_string(ObsStatus status);

// Feature indices, in order. The one-hots describe the previous advisory per axis.
enum Feature : std::uint8_t {
  kRelX,        // ft, intruder ahead of the ownship (+) along its ground track
  kRelY,        // ft, intruder to the right (+)
  kRelZ,        // ft, intruder above (+)
  kRelVx,       // ft/s, intruder minus ownship velocity, same frame
  kRelVy,       // ft/s
  kRelVz,       // ft/s
  kRange,       // ft, horizontal
  kSinBearing,  // bearing of the intruder from the ownship track, clockwise
  kCosBearing,
  kSinRelHeading,  // intruder track minus ownship track, clockwise
  kCosRelHeading,
  kOwnSpeed,       // ft/s, ground speed
  kIntruderSpeed,  // ft/s, ground speed
  kOwnVz,          // ft/s
  kIntruderVz,     // ft/s
  kTau,            // s, time to horizontal closest approach, in [0, kMaxTauS]
  kHmd,            // ft, horizontal miss distance at tau
  kVmd,            // ft, relative altitude at tau
  kPrevClimb,
  kPrevVerticalClear,
  kPrevDescend,
  kPrevLeft,
  kPrevHorizontalClear,
  kPrevRight,
  kAlertSeconds,  // s, how long the current alert has been issued (0 when clear of conflict)
};

// Name, unit and the range the normalisation clamps to, per feature (schemas/observation.md).
struct FeatureSpec {
  const char* name;
  const char* unit;
  float lo;
  float hi;
};
extern const std::array<FeatureSpec, kFeatureCount> kFeatureSpecs;

// Limits of a valid input (beyond them a track is corrupt, not merely far away).
inline constexpr float kMaxAbsPositionFt = 1.0e6F;
inline constexpr float kMaxAbsVelocityFtS = 2000.0F;

// Rounds to bus resolution (nearest step, ties to even), as encoding and decoding a frame would.
OwnshipState to_bus(const OwnshipState& state);
IntruderTrack to_bus(const IntruderTrack& track);

// Writes the kFeatureCount features for one intruder into `out` (which must hold them).
// On a status other than kOk nothing is written.
ObsStatus build_observation(const OwnshipState& own, const IntruderTrack& intruder,
                            const advisory::AdvisoryState& advisory, std::span<float> out);

}  // namespace acas::obs
