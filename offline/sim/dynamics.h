// Point-mass aircraft dynamics of the simulator (schemas/dynamics.md is the normative text): ground
// speed, track angle, altitude and vertical rate, advanced in fixed substeps of a 1 s decision
// step.
#pragma once

#include <cstdint>

namespace acas::offline {

inline constexpr double kStandardGravityFtS2 = 32.174;

// Everything that shapes how aircraft respond, with units in the names; the defaults are
// schemas/dynamics.md's.
struct DynamicsConfig {
  double turn_rate_deg_s = 3.0;                            // LEFT / RIGHT
  double climb_rate_ft_s = 25.0;                           // CLIMB / DESCEND, 1500 ft/min
  double vertical_accel_ft_s2 = kStandardGravityFtS2 / 4;  // g/4 towards the commanded rate
  std::uint32_t response_delay_s = 0;                      // pilot / autopilot delay, whole seconds
  std::uint32_t substeps = 10;                             // integration steps per second
  double min_speed_ft_s = 50.0;                            // ground speed limits under acceleration
  double max_speed_ft_s = 600.0;
};

// State of one aircraft. Track angle psi is clockwise from north, so velocity is
// (speed cos psi, speed sin psi) in (north, east).
struct AircraftState {
  double north_ft = 0.0;
  double east_ft = 0.0;
  double up_ft = 0.0;
  double speed_ft_s = 0.0;
  double track_rad = 0.0;
  double vz_ft_s = 0.0;
};

// What an aircraft is asked to do during a step: the vertical rate is reached at the configured
// vertical acceleration, turn rate and longitudinal acceleration act at once.
struct Command {
  double turn_rate_deg_s = 0.0;
  double target_vz_ft_s = 0.0;
  double accel_ft_s2 = 0.0;
};

double velocity_north(const AircraftState& s);
double velocity_east(const AircraftState& s);

// Advances `state` by one substep of dt seconds under `command`.
void integrate(AircraftState& state, const Command& command, double dt,
               const DynamicsConfig& config);

}  // namespace acas::offline
