// One encounter flown in closed loop, one 1 s decision at a time: the caller reads what the flight
// computer would see (observe), decides an advisory, and step() applies it to the ownship under
// the configured dynamics while the intruder flies its recorded commands. Training, evaluation,
// the policy plots and the CAN streamer all fly encounters through this one class.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "offline/sim/dynamics.h"
#include "offline/sim/encounter.h"
#include "runtime/core/advisory/advisory_state.h"
#include "runtime/core/obs/observation.h"

namespace acas::offline {

// DESIGN.md's NMAC: both separations below these at the same instant.
struct NmacConfig {
  double horizontal_ft = 500.0;
  double vertical_ft = 100.0;
};

struct StepResult {
  advisory::AdvisoryEvents events;  // of the advisory issued this step
  bool nmac = false;                // an NMAC began during this step
  bool done = false;                // the encounter is over: its end reached, or an NMAC
};

inline constexpr std::uint32_t kMaxResponseDelayS = 16;

// Everything that changes while an encounter is flown, plain data so a checkpoint can hold it.
struct RunState {
  AircraftState ownship;
  AircraftState intruder;
  advisory::AdvisoryState advisory;
  std::uint32_t time_s = 0;
  // Advisories waiting out the response delay: issued[t % kMaxResponseDelayS] is issued at t.
  std::array<std::uint8_t, kMaxResponseDelayS> issued{};
  std::uint8_t applied_action = advisory::kClearOfConflict;  // what the ownship flies now
  double pre_alert_vz_ft_s = 0.0;  // vertical rate when the applied advisory left COC
  bool nmac = false;
  bool alerted = false;
  bool reversed = false;
  double min_horizontal_ft = 0.0;  // closest horizontal separation so far
  double min_vertical_at_min_horizontal_ft = 0.0;
};

class EncounterRun {
 public:
  // The encounter must outlive the run; the configs are copied. Throws std::invalid_argument if the
  // delay exceeds kMaxResponseDelayS - 1 or substeps is 0.
  EncounterRun(const Encounter& encounter, const DynamicsConfig& dynamics,
               const NmacConfig& nmac = {});

  // What the flight computer receives now, at bus resolution (schemas/observation.md).
  obs::OwnshipState ownship_bus() const;
  obs::IntruderTrack intruder_bus() const;
  // The observation the network sees now and, with a look-ahead horizon, the one of the intruder
  // projected ahead after it (lookahead::build_rows, as the flight core builds them). Throws
  // std::runtime_error if the state is outside the observation's valid range (a diverged
  // simulation, not something a policy can cause).
  void observe(std::span<float> out, std::uint8_t lookahead_s = 0) const;

  // Issues `action` (0..8) for this second and flies it. Must not be called once done().
  StepResult step(std::uint8_t action);

  bool done() const { return state_.nmac || state_.time_s >= encounter_->duration_s; }
  const RunState& state() const { return state_; }
  // Restores a state saved from a run of the same encounter and configs (checkpoint resume).
  void restore(const RunState& state) { state_ = state; }
  const Encounter& encounter() const { return *encounter_; }

 private:
  Command ownship_command() const;
  bool check_nmac();

  const Encounter* encounter_;
  DynamicsConfig dynamics_;
  NmacConfig nmac_;
  RunState state_;
};

// Flies the encounter with the ownship never alerting; true if an NMAC happens.
bool unequipped_nmac(const Encounter& encounter, const DynamicsConfig& dynamics,
                     const NmacConfig& nmac = {});

}  // namespace acas::offline
