// LLCEM encounters: the geometry at TCA on the trajectories as flown is the sample's hmd, vmd,
// beta and chi; the simulator flies the sampled rates; candidates and sets are functions of
// (seed, id) at any thread count; stratified sets have their fraction and weights that
// re-weight them to the model; a fraction the method cannot reach is an error.
#include "offline/llcem/generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <utility>

#include "offline/sim/closed_loop.h"
#include "tests/unit/offline/llcem/cor_v1_model.h"

namespace acas::offline::llcem {
namespace {

using test_data::cor_v1;

double wrap_deg(double a) {
  return std::remainder(a, 360.0);
}

TEST(LlcemEncounters, GeometryAtTcaIsTheSamples) {
  const DynamicsConfig dynamics;
  const LlcemSource source(cor_v1(), {}, dynamics);
  int layer_outside = 0;
  for (std::uint64_t id = 0; id < 400; ++id) {
    // Half of them from the NMAC cell, so that small miss distances are well covered.
    const LlcemDraw d = source.draw(21, id, 0.5);
    const Encounter& e = d.encounter;
    ASSERT_NO_THROW(validate_encounter(e));
    EXPECT_EQ(e.duration_s, 50U);
    // Both as the simulator flies them, to t = 40 s, without stopping at an NMAC.
    const std::uint64_t substeps = 40 * dynamics.substeps;
    const AircraftState own = fly(e.ownship, e.ownship_commands, substeps, dynamics);
    const AircraftState intr = fly(e.intruder, e.intruder_commands, substeps, dynamics);
    const double dn = intr.north_ft - own.north_ft;
    const double de = intr.east_ft - own.east_ft;
    EXPECT_NEAR(std::hypot(dn, de), d.tca.hmd_ft, 1e-6 * (1.0 + d.tca.hmd_ft)) << id;
    EXPECT_NEAR(own.up_ft - intr.up_ft, d.tca.vmd_ft, 1e-6) << id;
    EXPECT_NEAR(
        wrap_deg((intr.track_rad - own.track_rad) * 180.0 / std::numbers::pi - d.tca.beta_deg), 0.0,
        1e-7)
        << id;
    // A closest approach: relative position across the relative velocity.
    const double rvn = velocity_north(intr) - velocity_north(own);
    const double rve = velocity_east(intr) - velocity_east(own);
    EXPECT_NEAR((dn * rvn + de * rve) / std::hypot(rvn, rve), 0.0, 1e-6 * (1.0 + d.tca.hmd_ft))
        << id;
    // chi: ahead (1) or behind (2) the ownship along its heading.
    const double ahead = dn * std::cos(own.track_rad) + de * std::sin(own.track_rad);
    if (d.tca.hmd_ft > 1.0 && std::fabs(ahead) > 1e-6) {
      EXPECT_EQ(ahead > 0.0 ? 1 : 2, d.tca.chi) << id << " ahead " << ahead;
    }
    // The intruder (the lower aircraft) is within its layer at TCA.
    EXPECT_NEAR(intr.up_ft, d.tca.intruder_up_ft, 1e-6);
    const double lo[] = {1000, 3000, 10000, 18000, 29000};
    const double hi[] = {3000, 10000, 18000, 29000, 50000};
    EXPECT_GE(intr.up_ft, lo[d.tca.layer - 1] - 1e-6);
    EXPECT_LE(intr.up_ft, hi[d.tca.layer - 1] + 1e-6);
    layer_outside += own.up_ft > hi[d.tca.layer - 1] ? 1 : 0;
    // The sample's values in the simulator's units.
    EXPECT_DOUBLE_EQ(d.tca.hmd_ft, d.sample.values[source.roles().hmd] * kFtPerNm);
    if (d.from_nmac_cell) {
      EXPECT_LT(d.tca.hmd_ft, 500.0 + 1e-3);
      EXPECT_LT(d.tca.vmd_ft, 100.0);
      EXPECT_TRUE(e.nominal_nmac) << id;
    }
  }
  EXPECT_LT(layer_outside, 400);
}

TEST(LlcemEncounters, SimulatorFliesTheSampledRates) {
  // Under a set's dynamics, whose speed limit no sampled speed reaches.
  const DynamicsConfig dynamics = llcem_set_dynamics(cor_v1(), {}, {});
  const LlcemSource source(cor_v1(), {}, dynamics);
  const Roles& r = source.roles();
  const Sampler& s = source.sampler();
  int fast = 0;
  for (std::uint64_t id = 0; id < 200; ++id) {
    const LlcemDraw d = source.draw(4, id);
    const Encounter& e = d.encounter;
    AircraftState a = e.ownship;
    const double v0 = s.value(d.sample, r.aircraft[0].speed, 0) * kFtSPerKt;
    const double vz0 = e.ownship.vz_ft_s;
    const double accel = s.value(d.sample, r.aircraft[0].accel, 0) * kFtSPerKt;
    // Horizontal speed sqrt(v^2 - hdot^2), the model's top bins included.
    const double expected0 = std::sqrt(v0 * v0 - vz0 * vz0);
    EXPECT_NEAR(a.speed_ft_s, expected0, 1e-4);  // vz0 rounded to the command's f32
    fast += expected0 > DynamicsConfig{}.max_speed_ft_s ? 1 : 0;
    for (std::uint32_t t = 0; t < e.duration_s; ++t) {
      const AircraftState before = a;
      const Command command = command_at(e.ownship_commands, t);
      for (std::uint32_t k = 0; k < dynamics.substeps; ++k) {
        integrate(a, command, 1.0 / dynamics.substeps, dynamics);
      }
      // Turn rate: exactly the sampled one (the simulator has no turn-rate limit of its own).
      const double turned = wrap_deg((a.track_rad - before.track_rad) * 180.0 / std::numbers::pi);
      EXPECT_NEAR(turned, s.value(d.sample, r.aircraft[0].turn_rate, t), 1e-5);
      // Speed: the sampled acceleration, held only by the lower limit.
      EXPECT_NEAR(a.speed_ft_s, std::max(before.speed_ft_s + accel, dynamics.min_speed_ft_s), 1e-4);
      // Vertical rate: towards the sampled one (ft/min / 60, within 45 deg of flight path) at the
      // simulator's vertical acceleration.
      const double target = std::clamp(s.value(d.sample, r.aircraft[0].vz, t) / 60.0,
                                       -before.speed_ft_s, before.speed_ft_s);
      EXPECT_NEAR(command.target_vz_ft_s, target, 1e-3);
      EXPECT_LE(std::fabs(a.vz_ft_s - before.vz_ft_s), dynamics.vertical_accel_ft_s2 + 1e-9);
    }
  }
  std::printf("200 ownships: %d start above the default limit of %.0f ft/s\n", fast,
              DynamicsConfig{}.max_speed_ft_s);
  EXPECT_GT(fast, 0);  // the top bins are in the sample, not only possible
}

TEST(LlcemEncounters, SetDynamicsCoverTheModelsSpeeds) {
  // cor_v1: 600 kt plus 5 kt/s for 50 s is 1434.6 ft/s, rounded up.
  EXPECT_EQ(llcem_set_dynamics(cor_v1(), {}, {}).max_speed_ft_s, 1500.0);
  SamplerConfig short_run;
  short_run.duration_s = 10;  // 600 kt + 50 kt = 1097 ft/s
  EXPECT_EQ(llcem_set_dynamics(cor_v1(), short_run, {}).max_speed_ft_s, 1100.0);
  DynamicsConfig faster;
  faster.max_speed_ft_s = 2000.0;
  faster.min_speed_ft_s = 80.0;
  const DynamicsConfig kept = llcem_set_dynamics(cor_v1(), {}, faster);
  EXPECT_EQ(kept.max_speed_ft_s, 2000.0);
  EXPECT_EQ(kept.min_speed_ft_s, 80.0);

  // A set is drawn under them and says so, with the redraw rules it was drawn by: some of its
  // aircraft start faster than the default limit, each encounter is the source's draw under them.
  const LlcemSet set =
      generate_llcem_set(ACAS_LLCEM_TEST_MODEL, {}, DynamicsConfig{}, 100, std::nullopt, 7, 1);
  EXPECT_EQ(set.dynamics.max_speed_ft_s, 1500.0);
  EXPECT_EQ(set.metadata.at("redrawn").size(), 3U);
  const LlcemSource source(cor_v1(), {}, set.dynamics);
  double fastest = 0.0;
  for (const Encounter& e : set.generated.encounters) {
    fastest = std::max({fastest, e.ownship.speed_ft_s, e.intruder.speed_ft_s});
    EXPECT_EQ(e.intruder.east_ft, source.draw(7, e.id).encounter.intruder.east_ft);
  }
  EXPECT_GT(fastest, DynamicsConfig{}.max_speed_ft_s);
}

// The lowest altitude either aircraft reaches on its own commands, at every substep.
double lowest_altitude(const Encounter& e, const DynamicsConfig& dynamics) {
  double lowest = std::min(e.ownship.up_ft, e.intruder.up_ft);
  for (const auto& [start, commands] :
       {std::pair{e.ownship, &e.ownship_commands}, std::pair{e.intruder, &e.intruder_commands}}) {
    AircraftState a = start;
    for (std::uint32_t t = 0; t < e.duration_s; ++t) {
      for (std::uint32_t k = 0; k < dynamics.substeps; ++k) {
        integrate(a, command_at(*commands, t), 1.0 / dynamics.substeps, dynamics);
        lowest = std::min(lowest, a.up_ft);
      }
    }
  }
  return lowest;
}

TEST(LlcemEncounters, RedrawsWhatNoOneFlies) {
  const DynamicsConfig dynamics = llcem_set_dynamics(cor_v1(), {}, {});
  const LlcemSource source(cor_v1(), {}, dynamics);
  // Candidates whose first draw flies an aircraft below 0 ft (seed 7, from the model; 139 of
  // 400,149 draws there) or starts inside an NMAC (10 there; the last one at the held-out
  // set's seed, a model draw of weight 2 in the NMAC stratum under the old rules).
  struct Case {
    std::uint64_t seed, id;
    double share;
    bool below_ground;
  };
  for (const Case c : {Case{7, 1776, 1.0, true}, Case{7, 3498, 1.0, true},
                       Case{20261221, 476, 0.5, true}, Case{7, 52561, 1.0, false},
                       Case{7, 89859, 1.0, false}, Case{20261221, 39457, 0.5, false}}) {
    const LlcemDraw d = source.draw(c.seed, c.id, c.share);
    const Encounter& e = d.encounter;
    EXPECT_EQ(d.redrawn.below_ground > 0, c.below_ground) << c.id;
    EXPECT_EQ(d.redrawn.nmac_at_start > 0, !c.below_ground) << c.id;
    EXPECT_EQ(d.redrawn.no_closest_approach, 0U) << c.id;
    const double lowest = lowest_altitude(e, dynamics);
    EXPECT_GE(lowest, 0.0) << c.id;
    EXPECT_NEAR(d.tca.lowest_up_ft, lowest, 1e-6) << c.id;  // flown from the origin, then moved
    EXPECT_FALSE(EncounterRun(e, dynamics).done()) << c.id;
    EXPECT_EQ(e.id, c.id);
  }
  // A draw kept at once is the draw the old rules kept: the stream is not disturbed.
  const LlcemDraw kept = source.draw(7, 1775);
  EXPECT_EQ(kept.redrawn.below_ground + kept.redrawn.nmac_at_start, 0U);
  CounterRng rng(7, 1775);
  const Sample again = source.sampler().sample(rng);
  EXPECT_EQ(again.bins, kept.sample.bins);
}

TEST(LlcemEncounters, SameSeedAndIdSameEncounterAnyThreadCount) {
  const DynamicsConfig dynamics;
  const LlcemSource source(cor_v1(), {}, dynamics);
  const GeneratedSet a = source.generate(300, 0.5, 3, 1);
  const GeneratedSet b = source.generate(300, 0.5, 3, 2);
  ASSERT_EQ(a.encounters.size(), b.encounters.size());
  EXPECT_EQ(a.candidates, b.candidates);
  for (std::size_t i = 0; i < a.encounters.size(); ++i) {
    const Encounter& x = a.encounters[i];
    const Encounter& y = b.encounters[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.weight, y.weight);
    EXPECT_EQ(std::memcmp(&x.ownship, &y.ownship, sizeof x.ownship), 0);
    EXPECT_EQ(std::memcmp(&x.intruder, &y.intruder, sizeof x.intruder), 0);
    ASSERT_EQ(x.intruder_commands.size(), y.intruder_commands.size());
  }
  const double share = source.model_share(0.5);
  const Encounter again = source.draw(3, a.encounters[7].id, share).encounter;
  EXPECT_EQ(again.intruder.east_ft, a.encounters[7].intruder.east_ft);
  EXPECT_NE(source.draw(4, a.encounters[7].id, share).encounter.intruder.east_ft,
            again.intruder.east_ft);
  // Without a fraction, ids 0 .. n-1 from the model itself, weight 1.
  const GeneratedSet plain = source.generate(50, std::nullopt, 3, 2);
  for (std::size_t i = 0; i < plain.encounters.size(); ++i) {
    EXPECT_EQ(plain.encounters[i].id, i);
    EXPECT_EQ(plain.encounters[i].weight, 1.0);
    EXPECT_EQ(plain.encounters[i].intruder.north_ft, source.draw(3, i).encounter.intruder.north_ft);
  }
}

TEST(LlcemEncounters, StratifiedSetHasTheFractionAndWeightsReweightToTheModel) {
  const DynamicsConfig dynamics;
  const LlcemSource source(cor_v1(), {}, dynamics);
  const GeneratedSet set = source.generate(2000, 0.5, 7, 2);
  ASSERT_EQ(set.encounters.size(), 2000U);
  std::size_t nmac = 0;
  double weight = 0.0;
  double nmac_weight = 0.0;
  for (const Encounter& e : set.encounters) {
    nmac += e.nominal_nmac ? 1 : 0;
    weight += e.weight;
    nmac_weight += e.nominal_nmac ? e.weight : 0.0;
  }
  EXPECT_EQ(nmac, 1000U);
  EXPECT_NEAR(weight, 2000.0, 1e-6);
  // The re-weighted NMAC share is the model's: the cell's count share, 974 / 393,077 = 0.25 %
  // with prior 0 (a little more with prior 1), plus the few NMACs away from TCA.
  const double p = nmac_weight / weight;
  std::printf("likelihood weighting, 2000 of 50 %%: %llu candidates, P(nominal NMAC) = %.5f\n",
              static_cast<unsigned long long>(set.candidates), p);
  EXPECT_NEAR(p, set.nominal_nmac_probability, 1e-12);
  EXPECT_GT(p, 0.0018);
  EXPECT_LT(p, 0.0040);
  // About one candidate per encounter, against some 200 by rejection.
  EXPECT_LT(set.candidates, 2600U);
  for (std::size_t i = 0; i < set.encounters.size(); i += 97) {
    EXPECT_EQ(set.encounters[i].nominal_nmac, unequipped_nmac(set.encounters[i], dynamics));
  }
}

TEST(LlcemEncounters, RejectionSamplingMeasuresTheNaturalRate) {
  const DynamicsConfig dynamics;
  const LlcemSource source(cor_v1(), {}, dynamics);
  const GeneratedSet set = source.generate(10000, std::nullopt, 12, 2);
  const double rate = static_cast<double>(set.nominal_nmac_candidates) / 10000.0;
  std::printf("natural nominal NMAC rate on 10000 LLCEM encounters: %.5f\n", rate);
  // About 0.29 % (290 of 100,000 with seed 7): 29 expected here, a standard deviation of 5.4.
  EXPECT_GT(rate, 0.0012);
  EXPECT_LT(rate, 0.0050);
  EXPECT_EQ(set.nominal_nmac_probability, rate);
}

TEST(LlcemEncounters, ImpossibleFractionFailsInsteadOfLooping) {
  const DynamicsConfig dynamics;
  LlcemConfig config;
  config.nmac_method = NmacMethod::kRejection;
  const LlcemSource source(cor_v1(), config, dynamics);
  // Half of 200 needs some 36,000 candidates by rejection; the budget is 5 per encounter.
  try {
    source.generate(200, 0.5, 1, 2, 5.0);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("LLCEM encounters (rejection)"), std::string::npos) << what;
    EXPECT_NE(what.find("of 100 nominal-NMAC"), std::string::npos) << what;
    EXPECT_NE(what.find("--nmac-method weighting"), std::string::npos) << what;
  }
}

TEST(LlcemEncounters, RejectsBadConfigAndModels) {
  const DynamicsConfig dynamics;
  LlcemConfig config;
  config.tca_s = 50;
  EXPECT_THROW(LlcemSource(cor_v1(), config, dynamics), std::invalid_argument);
  EXPECT_THROW(nmac_method_from_string("magic"), std::invalid_argument);
  EXPECT_EQ(nmac_method_from_string("rejection"), NmacMethod::kRejection);
  Model renamed = cor_v1();
  renamed.initial.labels[renamed.variable("hmd")] = "HMD";
  try {
    LlcemSource(renamed, {}, dynamics);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"hmd\""), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace acas::offline::llcem
