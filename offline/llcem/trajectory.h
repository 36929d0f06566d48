// From an LLCEM sample to the project's Encounter (data/encounter-models/SPEC.md section 4): each
// aircraft's sampled speed, acceleration, vertical rate and turn rate become its command list, the
// simulator flies both, and rigid moves place them so that at the time of closest approach the
// geometry is the sample's hmd, vmd, beta and chi in its altitude layer. Aircraft 1 is the
// ownship. schemas/encounters.md ("LLCEM source") says what the simulator's limits change.
#pragma once

#include <cstdint>
#include <optional>

#include "offline/common/counter_rng.h"
#include "offline/llcem/sampler.h"
#include "offline/sim/dynamics.h"
#include "offline/sim/encounter.h"

namespace acas::offline::llcem {

// SPEC 4.1.
inline constexpr double kFtPerNm = 6076.12;
inline constexpr double kFtSPerKt = kFtPerNm / 3600.0;

// Which initial variable plays which part, found by cor_v1's labels.
struct AircraftRoles {
  std::uint32_t speed = 0;      // v_i, kt (along the 3-D path)
  std::uint32_t accel = 0;      // \dot v_i, kt/s
  std::uint32_t vz = 0;         // \dot h_i, ft/min
  std::uint32_t turn_rate = 0;  // \dot \psi_i, deg/s
};
struct Roles {
  std::uint32_t layer = 0;  // L, category 1..5
  std::uint32_t chi = 0;    // 1: intruder ahead of the ownship at TCA, 2: behind
  std::uint32_t beta = 0;   // deg, intruder heading minus ownship heading at TCA
  std::uint32_t hmd = 0;    // NM
  std::uint32_t vmd = 0;    // ft, ownship above the intruder
  AircraftRoles aircraft[2];
};

// Throws std::invalid_argument naming the variable if the model lacks one of these labels or
// one has the wrong kind (numeric / categorical, bins of L and chi).
Roles find_roles(const Model& model);

// What a sample asks for at TCA, in the simulator's units, and the lowest altitude that placing
// it there gives.
struct TcaGeometry {
  double hmd_ft = 0.0;
  double vmd_ft = 0.0;
  double beta_deg = 0.0;
  int chi = 1;
  std::uint32_t layer = 1;
  double intruder_up_ft = 0.0;  // drawn within the layer (SPEC 4.4, [LL] behaviour)
  // Of either aircraft on its own commands, at every substep from t = 0 to the end.
  double lowest_up_ft = 0.0;
};

// The encounter of `sample`, its duration the sampler's, TCA at tca_s: one draw of the ownship's
// heading at TCA (uniform) and of the intruder's altitude in the layer from `rng`. The weight is
// left at 1 and nominal_nmac unset. Empty when the relative velocity at TCA is too small to define
// a closest approach (below 1 ft/s: SPEC 4.3 rejects, the caller redraws).
std::optional<Encounter> to_encounter(const Sample& sample, const Sampler& sampler,
                                      const Roles& roles, std::uint32_t tca_s,
                                      const DynamicsConfig& dynamics, CounterRng& rng,
                                      TcaGeometry& tca);

}  // namespace acas::offline::llcem
