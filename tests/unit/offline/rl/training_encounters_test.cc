// Where training episodes come from: the uniform generator, the LLCEM at a training NMAC rate,
// or a mix, each a function of (seed, id) alone.
#include "offline/rl/training_encounters.h"

#include <gtest/gtest.h>

#include <cstddef>

#include "offline/rl/train_config.h"
#include "offline/sim/closed_loop.h"

namespace acas::offline {
namespace {

double nmac_share(const TrainingEncounters& source, std::size_t n) {
  std::size_t nmac = 0;
  for (std::size_t id = 0; id < n; ++id) {
    nmac += source.draw(11, id).nominal_nmac ? 1 : 0;
  }
  return static_cast<double>(nmac) / static_cast<double>(n);
}

TEST(TrainingEncounters, TheTrainingNmacRateSetsTheShareOfNmacEpisodes) {
  TrainConfig c;
  c.source.kind = EncounterSourceKind::kLlcem;
  c.source.nmac_rate = 0.5;
  const double half = nmac_share(TrainingEncounters(c), 400);
  EXPECT_GT(half, 0.40);
  EXPECT_LT(half, 0.60);
  c.source.nmac_rate = 0.0;  // the model as it is: about 0.3 % NMACs
  EXPECT_LT(nmac_share(TrainingEncounters(c), 400), 0.02);
}

TEST(TrainingEncounters, AnEpisodeIsAFunctionOfSeedAndIdAlone) {
  TrainConfig c;
  c.source.kind = EncounterSourceKind::kMix;
  c.source.llcem_share = 0.5;
  const TrainingEncounters a(c);
  const TrainingEncounters b(c);
  std::size_t llcem = 0;
  for (std::uint64_t id = 0; id < 200; ++id) {
    const Encounter x = a.draw(5, id);
    const Encounter y = b.draw(5, id);
    EXPECT_EQ(x.duration_s, y.duration_s);
    EXPECT_EQ(x.intruder.north_ft, y.intruder.north_ft);
    EXPECT_EQ(x.weight, y.weight);
    // An LLCEM draw from the NMAC-enriched mixture carries its likelihood ratio; a uniform one 1.
    llcem += x.weight != 1.0 ? 1 : 0;
  }
  EXPECT_GT(llcem, 70u);
  EXPECT_LT(llcem, 130u);
  c.source.kind = EncounterSourceKind::kUniform;
  EXPECT_EQ(TrainingEncounters(c).draw(5, 0).weight, 1.0);
}

TEST(TrainingEncounters, TheConfigReadsAndWritesTheSource) {
  const TrainConfig c = train_config_from_json(
      {{"encounter_source", {{"kind", "llcem"}, {"nmac_rate", 0.2}}}}, "t.json");
  EXPECT_EQ(c.source.kind, EncounterSourceKind::kLlcem);
  EXPECT_DOUBLE_EQ(c.source.nmac_rate, 0.2);
  EXPECT_EQ(train_config_from_json(to_json(c), "again").source.nmac_rate, 0.2);
  EXPECT_THROW(train_config_from_json({{"encounter_source", {{"nmac_rate", 0.99}}}}, "t.json"),
               std::runtime_error);
}

// At a training NMAC rate of 0.95, seed 3, draw 9523 started inside an NMAC: nothing to decide
// (stepping such a run threw, and failed study runs at high training NMAC rates). The LLCEM
// source now redraws such draws from the same stream (schemas/encounters.md, "What a set
// keeps"), so the trainer's draw_playable takes every LLCEM id in turn.
TEST(TrainingEncounters, LlcemEpisodesNeverStartInsideAnNmac) {
  TrainConfig c;
  c.source.kind = EncounterSourceKind::kLlcem;
  c.source.nmac_rate = 0.95;
  const TrainingEncounters source(c);
  EXPECT_FALSE(EncounterRun(source.draw(3, 9523), c.dynamics).done());
  std::uint64_t id = 9522;
  for (std::uint64_t expected = 9522; expected < 9526; ++expected) {
    const Encounter e = source.draw_playable(3, id);
    EXPECT_EQ(id, expected + 1);
    EXPECT_EQ(e.intruder.north_ft, source.draw(3, expected).intruder.north_ft);
  }
}

}  // namespace
}  // namespace acas::offline
