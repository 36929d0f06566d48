#include "offline/sim/uniform_generator.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "offline/common/counter_rng.h"

namespace acas::offline {

namespace {

void check_range(const UniformRange& r, const char* field, double min, double max) {
  if (!std::isfinite(r.lo) || !std::isfinite(r.hi) || r.lo > r.hi || r.lo < min || r.hi > max) {
    throw std::invalid_argument(std::string(field) + ": [" + std::to_string(r.lo) + ", " +
                                std::to_string(r.hi) + "] must be an ascending range within [" +
                                std::to_string(min) + ", " + std::to_string(max) + "]");
  }
}

void check_positive(double value, const char* field) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(field) + " must be positive");
  }
}

// The intruder's commands: clear segments hold its track and initial vertical rate; a maneuver
// segment flies one of the eight alerting actions, as an ownship advisory would.
std::vector<CommandSegment> intruder_commands(const UniformEncounterConfig& c, double vz0,
                                              CounterRng& rng) {
  std::vector<CommandSegment> segments;
  const double clear_share = c.mean_clear_s / (c.mean_clear_s + c.mean_maneuver_s);
  bool maneuver = !rng.bernoulli(clear_share);  // start in the chain's stationary distribution
  for (std::uint32_t t = 0; t < c.duration_s;) {
    CommandSegment s;
    s.start_s = t;
    s.target_vz_ft_s = static_cast<float>(vz0);
    if (maneuver) {
      std::uint64_t action = rng.below(8);
      action += action >= advisory::kClearOfConflict ? 1 : 0;
      const auto a = static_cast<std::uint8_t>(action);
      s.turn_rate_deg_s =
          static_cast<float>(advisory::horizontal_sense(a) * c.intruder_turn_rate_deg_s);
      const int v = advisory::vertical_sense(a);
      if (v != 0) {
        s.target_vz_ft_s = static_cast<float>(v * c.intruder_climb_rate_ft_s);
      }
    }
    segments.push_back(s);
    t += rng.geometric_seconds(maneuver ? c.mean_maneuver_s : c.mean_clear_s);
    maneuver = !maneuver;
  }
  return segments;
}

Encounter draw_candidate(const UniformEncounterConfig& c, const DynamicsConfig& dynamics,
                         CounterRng& rng) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  Encounter e;
  e.duration_s = c.duration_s;
  e.ownship.speed_ft_s = rng.uniform(c.ownship_speed_ft_s.lo, c.ownship_speed_ft_s.hi);
  e.ownship.track_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
  e.ownship.vz_ft_s = rng.uniform(c.ownship_vz_ft_s.lo, c.ownship_vz_ft_s.hi);
  e.intruder.speed_ft_s = rng.uniform(c.intruder_speed_ft_s.lo, c.intruder_speed_ft_s.hi);
  e.intruder.track_rad = std::remainder(e.ownship.track_rad + rng.uniform(0.0, kTwoPi), kTwoPi);
  e.intruder.vz_ft_s = rng.uniform(c.intruder_vz_ft_s.lo, c.intruder_vz_ft_s.hi);
  e.ownship_commands = {CommandSegment{0, 0.0F, static_cast<float>(e.ownship.vz_ft_s), 0.0F}};
  e.intruder_commands = intruder_commands(c, e.intruder.vz_ft_s, rng);

  // Both fly their own commands from the origin to the chosen moment; the intruder's start is
  // then shifted so that, at that moment, it sits at the drawn miss distances across the
  // relative track. Translation changes nothing else in the dynamics.
  const double t_cpa = rng.uniform(c.cpa_time_s.lo, c.cpa_time_s.hi);
  const auto substeps = static_cast<std::uint64_t>(std::llround(t_cpa * dynamics.substeps));
  const AircraftState own = fly(e.ownship, e.ownship_commands, substeps, dynamics);
  const AircraftState intr = fly(e.intruder, e.intruder_commands, substeps, dynamics);
  const double rvn = velocity_north(intr) - velocity_north(own);
  const double rve = velocity_east(intr) - velocity_east(own);
  const double rv = std::hypot(rvn, rve);
  const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
  const double hmd = rng.uniform(0.0, c.hmd_max_ft);
  const double vmd = rng.uniform(-c.vmd_max_ft, c.vmd_max_ft);
  // Across the relative track; a (measure-zero) zero relative velocity picks east.
  const double un = rv > 0.0 ? -rve / rv : 0.0;
  const double ue = rv > 0.0 ? rvn / rv : 1.0;
  e.intruder.north_ft = own.north_ft + side * hmd * un - intr.north_ft;
  e.intruder.east_ft = own.east_ft + side * hmd * ue - intr.east_ft;
  e.intruder.up_ft = own.up_ft + vmd - intr.up_ft;
  return e;
}

}  // namespace

void validate(const UniformEncounterConfig& c) {
  if (c.duration_s == 0 || c.duration_s > 3600) {
    throw std::invalid_argument("duration_s must be in 1 .. 3600");
  }
  check_range(c.ownship_speed_ft_s, "ownship_speed_ft_s", 0.0, 2000.0);
  check_range(c.intruder_speed_ft_s, "intruder_speed_ft_s", 0.0, 2000.0);
  check_range(c.ownship_vz_ft_s, "ownship_vz_ft_s", -200.0, 200.0);
  check_range(c.intruder_vz_ft_s, "intruder_vz_ft_s", -200.0, 200.0);
  check_range(c.cpa_time_s, "cpa_time_s", 0.0, static_cast<double>(c.duration_s));
  check_positive(c.hmd_max_ft, "hmd_max_ft");
  check_positive(c.vmd_max_ft, "vmd_max_ft");
  if (!std::isfinite(c.min_initial_range_ft) || c.min_initial_range_ft < 0.0) {
    throw std::invalid_argument("min_initial_range_ft must be >= 0");
  }
  check_positive(c.mean_maneuver_s, "mean_maneuver_s");
  check_positive(c.mean_clear_s, "mean_clear_s");
  if (!std::isfinite(c.intruder_turn_rate_deg_s) || c.intruder_turn_rate_deg_s < 0.0) {
    throw std::invalid_argument("intruder_turn_rate_deg_s must be >= 0");
  }
  if (!std::isfinite(c.intruder_climb_rate_ft_s) || c.intruder_climb_rate_ft_s < 0.0) {
    throw std::invalid_argument("intruder_climb_rate_ft_s must be >= 0");
  }
}

Encounter draw_uniform_encounter(const UniformEncounterConfig& config,
                                 const DynamicsConfig& dynamics, std::uint64_t seed,
                                 std::uint64_t id) {
  CounterRng rng(seed, id);
  // Redraws from the same stream stay a function of (seed, id). A start closer than the minimum
  // needs a slow overtake; one in a hundred draws is generous, a thousand is a broken config.
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Encounter e = draw_candidate(config, dynamics, rng);
    const double range = std::hypot(e.intruder.north_ft, e.intruder.east_ft);
    if (range >= config.min_initial_range_ft) {
      e.id = id;
      e.nominal_nmac = unequipped_nmac(e, dynamics);
      return e;
    }
  }
  throw std::runtime_error(
      "uniform encounters: 1000 draws in a row started closer than min_initial_range_ft; "
      "widen the speed ranges or lower min_initial_range_ft");
}

GeneratedSet generate_uniform_set(const UniformEncounterConfig& config,
                                  const DynamicsConfig& dynamics, std::size_t count,
                                  std::optional<double> fraction, std::uint64_t seed,
                                  unsigned threads, double max_candidates_per_encounter) {
  validate(config);
  SetRequest request;
  request.count = count;
  request.nominal_nmac_fraction = fraction;
  request.threads = threads;
  request.max_candidates_per_encounter = max_candidates_per_encounter;
  request.source = "uniform encounters";
  request.advice = "change the fraction or the geometry (hmd_max_ft, vmd_max_ft)";
  return generate_stratified_set(
      [&](std::uint64_t id) { return draw_uniform_encounter(config, dynamics, seed, id); },
      request);
}

}  // namespace acas::offline
