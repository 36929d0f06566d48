#include "offline/sim/dynamics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace acas::offline {

double velocity_north(const AircraftState& s) {
  return s.speed_ft_s * std::cos(s.track_rad);
}
double velocity_east(const AircraftState& s) {
  return s.speed_ft_s * std::sin(s.track_rad);
}

void integrate(AircraftState& state, const Command& command, double dt,
               const DynamicsConfig& config) {
  const double vn0 = velocity_north(state);
  const double ve0 = velocity_east(state);
  const double vz0 = state.vz_ft_s;

  const double max_dvz = config.vertical_accel_ft_s2 * dt;
  state.vz_ft_s = vz0 + std::clamp(command.target_vz_ft_s - vz0, -max_dvz, max_dvz);
  state.speed_ft_s = std::clamp(state.speed_ft_s + command.accel_ft_s2 * dt, config.min_speed_ft_s,
                                config.max_speed_ft_s);
  state.track_rad += command.turn_rate_deg_s * (std::numbers::pi / 180.0) * dt;
  state.track_rad = std::remainder(state.track_rad, 2.0 * std::numbers::pi);

  // Trapezoidal position update: second order in dt, so 10 substeps put a 3 deg/s turn within
  // a fraction of a foot of the exact arc over an encounter.
  state.north_ft += 0.5 * (vn0 + velocity_north(state)) * dt;
  state.east_ft += 0.5 * (ve0 + velocity_east(state)) * dt;
  state.up_ft += 0.5 * (vz0 + state.vz_ft_s) * dt;
}

}  // namespace acas::offline
