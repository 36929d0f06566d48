#include "offline/llcem/trajectory.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace acas::offline::llcem {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegToRad = kPi / 180.0;
// Below this relative speed at TCA the closest approach is not defined (SPEC 4.3: reject).
constexpr double kMinRelativeSpeedFtS = 1.0;

// Altitude layers at TCA, ft (SPEC 4.4, as [S] uses them).
constexpr std::array<std::array<double, 2>, 5> kLayersFt = {{{1000.0, 3000.0},
                                                             {3000.0, 10000.0},
                                                             {10000.0, 18000.0},
                                                             {18000.0, 29000.0},
                                                             {29000.0, 50000.0}}};

std::uint32_t numeric(const Model& m, const char* label) {
  const std::uint32_t v = m.variable(label);
  if (m.categorical(v)) {
    throw std::invalid_argument(std::string("model variable \"") + label +
                                "\" must have bin edges, not '*'");
  }
  return v;
}

std::uint32_t categorical(const Model& m, const char* label, std::uint32_t max_bins) {
  const std::uint32_t v = m.variable(label);
  if (!m.categorical(v) || m.initial.bins[v] > max_bins) {
    throw std::invalid_argument(std::string("model variable \"") + label +
                                "\" must be categorical ('*') with at most " +
                                std::to_string(max_bins) + " categories");
  }
  return v;
}

// (north, east); in the ownship's frame at TCA, (ahead, right).
struct Xy {
  double n = 0.0, e = 0.0;
};
Xy rotate(Xy p, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * p.n - s * p.e, s * p.n + c * p.e};
}

struct Flight {
  AircraftState start;  // at the origin, track 0
  std::vector<CommandSegment> commands;
};

// One aircraft's sampled dynamics as simulator commands, a segment wherever they change (SPEC
// 4.1, 4.2). The simulator's speed is the horizontal ground speed: at t = 0 it is
// sqrt(v^2 - hdot^2) with hdot clamped to +-v sin 45 deg; afterwards it changes at the sampled
// acceleration within the simulator's speed limits, and the vertical rate is held to the same
// 45 deg flight path angle (|vz| <= horizontal speed).
Flight flight_of(const Sample& sample, const Sampler& sampler, const AircraftRoles& r,
                 const DynamicsConfig& dynamics) {
  const std::uint32_t duration = sampler.config().duration_s;
  const double v0 = sampler.value(sample, r.speed, 0) * kFtSPerKt;
  const double accel = sampler.value(sample, r.accel, 0) * kFtSPerKt;
  const double max_vz0 = v0 * std::numbers::sqrt2 / 2.0;
  const double vz0 = std::clamp(sampler.value(sample, r.vz, 0) / 60.0, -max_vz0, max_vz0);
  const double speed0 =
      std::clamp(std::sqrt(v0 * v0 - vz0 * vz0), dynamics.min_speed_ft_s, dynamics.max_speed_ft_s);
  Flight f;
  for (std::uint32_t t = 0; t < duration; ++t) {
    const double speed =
        std::clamp(speed0 + accel * t, dynamics.min_speed_ft_s, dynamics.max_speed_ft_s);
    const double vz = std::clamp(sampler.value(sample, r.vz, t) / 60.0, -speed, speed);
    const CommandSegment c{t, static_cast<float>(sampler.value(sample, r.turn_rate, t)),
                           static_cast<float>(vz), static_cast<float>(accel)};
    const CommandSegment* last = f.commands.empty() ? nullptr : &f.commands.back();
    if (last == nullptr || c.turn_rate_deg_s != last->turn_rate_deg_s ||
        c.target_vz_ft_s != last->target_vz_ft_s || c.accel_ft_s2 != last->accel_ft_s2) {
      f.commands.push_back(c);
    }
  }
  f.start.speed_ft_s = speed0;
  f.start.vz_ft_s = f.commands.front().target_vz_ft_s;
  return f;
}

struct Flown {
  AircraftState at_tca;
  double lowest_up_ft = 0.0;  // over the whole duration, relative to the start
};

// As offline::fly integrates (so the placement at TCA is exact), and on to the end of the
// encounter for the lowest altitude, which only the whole flight shows.
Flown fly_to(const Flight& f, std::uint64_t tca_substeps, std::uint64_t total_substeps,
             const DynamicsConfig& dynamics) {
  const double dt = 1.0 / dynamics.substeps;
  AircraftState s = f.start;
  Flown flown;
  for (std::uint64_t k = 0; k < total_substeps; ++k) {
    if (k == tca_substeps) {
      flown.at_tca = s;
    }
    integrate(s, command_at(f.commands, static_cast<std::uint32_t>(k / dynamics.substeps)), dt,
              dynamics);
    flown.lowest_up_ft = std::min(flown.lowest_up_ft, s.up_ft);
  }
  return flown;
}

}  // namespace

Roles find_roles(const Model& m) {
  Roles r;
  r.layer = categorical(m, "L", static_cast<std::uint32_t>(kLayersFt.size()));
  r.chi = categorical(m, "\\chi", 2);
  r.beta = numeric(m, "\\beta");
  r.hmd = numeric(m, "hmd");
  r.vmd = numeric(m, "vmd");
  for (int i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i + 1);
    r.aircraft[i] = {numeric(m, ("v_" + n).c_str()), numeric(m, ("\\dot v_" + n).c_str()),
                     numeric(m, ("\\dot h_" + n).c_str()),
                     numeric(m, ("\\dot \\psi_" + n).c_str())};
  }
  return r;
}

std::optional<Encounter> to_encounter(const Sample& sample, const Sampler& sampler,
                                      const Roles& roles, std::uint32_t tca_s,
                                      const DynamicsConfig& dynamics, CounterRng& rng,
                                      TcaGeometry& tca) {
  Flight own = flight_of(sample, sampler, roles.aircraft[0], dynamics);
  Flight intruder = flight_of(sample, sampler, roles.aircraft[1], dynamics);
  tca.hmd_ft = sampler.value(sample, roles.hmd, 0) * kFtPerNm;
  tca.vmd_ft = sampler.value(sample, roles.vmd, 0);
  tca.beta_deg = sampler.value(sample, roles.beta, 0);
  tca.chi = static_cast<int>(sampler.value(sample, roles.chi, 0));
  tca.layer = static_cast<std::uint32_t>(sampler.value(sample, roles.layer, 0));

  // Both fly their commands from the origin with track 0 to TCA, as the simulator flies them;
  // the dynamics are invariant under rotations and translations, so moving the start moves the
  // whole flown track (SPEC 4.3).
  const std::uint64_t substeps = std::uint64_t{tca_s} * dynamics.substeps;
  const std::uint64_t total = std::uint64_t{sampler.config().duration_s} * dynamics.substeps;
  const Flown a1 = fly_to(own, substeps, total, dynamics);
  const Flown a2 = fly_to(intruder, substeps, total, dynamics);

  // In the ownship's frame at TCA (x ahead, y to the right): the relative velocity, and the miss
  // vector across it, on the side chi names.
  const double beta = tca.beta_deg * kDegToRad;
  const Xy rel_v{a2.at_tca.speed_ft_s * std::cos(beta) - a1.at_tca.speed_ft_s,
                 a2.at_tca.speed_ft_s * std::sin(beta)};
  const double rel_speed = std::hypot(rel_v.n, rel_v.e);
  if (rel_speed < kMinRelativeSpeedFtS) {
    return std::nullopt;
  }
  Xy miss{-tca.hmd_ft * rel_v.e / rel_speed, tca.hmd_ft * rel_v.n / rel_speed};
  if ((tca.chi == 1 && miss.n < 0.0) || (tca.chi == 2 && miss.n >= 0.0)) {
    miss = {-miss.n, -miss.e};
  }

  // The ownship starts at the origin and has heading H at TCA; the intruder heading H + beta and
  // the miss vector from the ownship.
  const double heading = rng.uniform(-kPi, kPi);
  const double turn1 = heading - a1.at_tca.track_rad;
  const double turn2 = heading + beta - a2.at_tca.track_rad;
  const Xy p1 = rotate({a1.at_tca.north_ft, a1.at_tca.east_ft}, turn1);
  const Xy d = rotate(miss, heading);
  const Xy p2 = rotate({a2.at_tca.north_ft, a2.at_tca.east_ft}, turn2);
  own.start.track_rad = std::remainder(turn1, 2.0 * kPi);
  intruder.start.track_rad = std::remainder(turn2, 2.0 * kPi);
  intruder.start.north_ft = p1.n + d.n - p2.n;
  intruder.start.east_ft = p1.e + d.e - p2.e;

  // SPEC 4.4, [LL] behaviour: the lower aircraft (the intruder) is within the layer at TCA, the
  // ownship vmd above it.
  const auto& layer = kLayersFt[tca.layer - 1];
  tca.intruder_up_ft = rng.uniform(layer[0], layer[1]);
  intruder.start.up_ft = tca.intruder_up_ft - a2.at_tca.up_ft;
  own.start.up_ft = tca.intruder_up_ft + tca.vmd_ft - a1.at_tca.up_ft;
  tca.lowest_up_ft =
      std::min(own.start.up_ft + a1.lowest_up_ft, intruder.start.up_ft + a2.lowest_up_ft);

  Encounter e;
  e.duration_s = sampler.config().duration_s;
  e.ownship = own.start;
  e.intruder = intruder.start;
  e.ownship_commands = std::move(own.commands);
  e.intruder_commands = std::move(intruder.commands);
  return e;
}

}  // namespace acas::offline::llcem
