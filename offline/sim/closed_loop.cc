#include "offline/sim/closed_loop.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "runtime/core/lookahead/lookahead.h"

namespace acas::offline {

namespace {

obs::OwnshipState ownship_velocity(const AircraftState& s) {
  return {static_cast<float>(velocity_north(s)), static_cast<float>(velocity_east(s)),
          static_cast<float>(s.vz_ft_s)};
}

}  // namespace

EncounterRun::EncounterRun(const Encounter& encounter, const DynamicsConfig& dynamics,
                           const NmacConfig& nmac)
    : encounter_(&encounter), dynamics_(dynamics), nmac_(nmac) {
  if (dynamics.response_delay_s >= kMaxResponseDelayS) {
    throw std::invalid_argument("response_delay_s must be below " +
                                std::to_string(kMaxResponseDelayS) + " s");
  }
  if (dynamics.substeps == 0) {
    throw std::invalid_argument("substeps must be at least 1");
  }
  state_.ownship = encounter.ownship;
  state_.intruder = encounter.intruder;
  state_.issued.fill(advisory::kClearOfConflict);
  state_.min_horizontal_ft = INFINITY;
  check_nmac();
}

obs::OwnshipState EncounterRun::ownship_bus() const {
  return obs::to_bus(ownship_velocity(state_.ownship));
}

obs::IntruderTrack EncounterRun::intruder_bus() const {
  const AircraftState& o = state_.ownship;
  const AircraftState& i = state_.intruder;
  const obs::IntruderTrack track{
      static_cast<float>(i.north_ft - o.north_ft), static_cast<float>(i.east_ft - o.east_ft),
      static_cast<float>(i.up_ft - o.up_ft),       static_cast<float>(velocity_north(i)),
      static_cast<float>(velocity_east(i)),        static_cast<float>(i.vz_ft_s)};
  return obs::to_bus(track);
}

void EncounterRun::observe(std::span<float> out, std::uint8_t lookahead_s) const {
  const obs::ObsStatus status =
      lookahead::build_rows(ownship_bus(), intruder_bus(), state_.advisory, lookahead_s, out);
  if (status != obs::ObsStatus::kOk) {
    throw std::runtime_error("encounter " + std::to_string(encounter_->id) +
                             " at t = " + std::to_string(state_.time_s) +
                             " s: observation refused: " + obs::to_string(status));
  }
}

Command EncounterRun::ownship_command() const {
  const Command nominal = command_at(encounter_->ownship_commands, state_.time_s);
  const std::uint8_t a = state_.applied_action;
  if (a == advisory::kClearOfConflict) {
    return nominal;
  }
  Command c = nominal;
  switch (advisory::vertical_of(a)) {
    case advisory::Vertical::kClimb:
      c.target_vz_ft_s = dynamics_.climb_rate_ft_s;
      break;
    case advisory::Vertical::kDescend:
      c.target_vz_ft_s = -dynamics_.climb_rate_ft_s;
      break;
    case advisory::Vertical::kClear:
      c.target_vz_ft_s = state_.pre_alert_vz_ft_s;
      break;
  }
  switch (advisory::horizontal_of(a)) {
    case advisory::Horizontal::kLeft:
      c.turn_rate_deg_s = -dynamics_.turn_rate_deg_s;
      break;
    case advisory::Horizontal::kRight:
      c.turn_rate_deg_s = dynamics_.turn_rate_deg_s;
      break;
    case advisory::Horizontal::kClear:
      c.turn_rate_deg_s = 0.0;
      break;
  }
  return c;
}

bool EncounterRun::check_nmac() {
  const double dn = state_.intruder.north_ft - state_.ownship.north_ft;
  const double de = state_.intruder.east_ft - state_.ownship.east_ft;
  const double dz = std::fabs(state_.intruder.up_ft - state_.ownship.up_ft);
  const double horizontal = std::sqrt(dn * dn + de * de);
  if (horizontal < state_.min_horizontal_ft) {
    state_.min_horizontal_ft = horizontal;
    state_.min_vertical_at_min_horizontal_ft = dz;
  }
  if (horizontal < nmac_.horizontal_ft && dz < nmac_.vertical_ft) {
    state_.nmac = true;
  }
  return state_.nmac;
}

StepResult EncounterRun::step(std::uint8_t action) {
  if (done()) {
    throw std::logic_error("EncounterRun::step called after the encounter ended");
  }
  if (action >= advisory::kActionCount) {
    throw std::invalid_argument("action " + std::to_string(action) + " is not in 0..8");
  }
  StepResult result;
  result.events = state_.advisory.update(action);
  state_.alerted = state_.alerted || result.events.alert;
  state_.reversed = state_.reversed || result.events.reversal;

  const std::uint32_t delay = dynamics_.response_delay_s;
  state_.issued[state_.time_s % kMaxResponseDelayS] = action;
  const std::uint8_t applied = state_.time_s >= delay
                                   ? state_.issued[(state_.time_s - delay) % kMaxResponseDelayS]
                                   : advisory::kClearOfConflict;
  if (state_.applied_action == advisory::kClearOfConflict &&
      applied != advisory::kClearOfConflict) {
    state_.pre_alert_vz_ft_s = state_.ownship.vz_ft_s;
  }
  state_.applied_action = applied;

  const Command own = ownship_command();
  const Command intruder = command_at(encounter_->intruder_commands, state_.time_s);
  const double dt = 1.0 / dynamics_.substeps;
  for (std::uint32_t k = 0; k < dynamics_.substeps && !state_.nmac; ++k) {
    integrate(state_.ownship, own, dt, dynamics_);
    integrate(state_.intruder, intruder, dt, dynamics_);
    result.nmac = check_nmac();
  }
  ++state_.time_s;
  result.done = done();
  return result;
}

bool unequipped_nmac(const Encounter& encounter, const DynamicsConfig& dynamics,
                     const NmacConfig& nmac) {
  EncounterRun run(encounter, dynamics, nmac);
  while (!run.done()) {
    run.step(advisory::kClearOfConflict);
  }
  return run.state().nmac;
}

}  // namespace acas::offline
