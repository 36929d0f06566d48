#include "offline/rl/training_encounters.h"

#include <stdexcept>
#include <string>

#include "offline/common/counter_rng.h"
#include "offline/sim/closed_loop.h"
#include "offline/sim/uniform_generator.h"

namespace acas::offline {

namespace {

constexpr std::uint64_t kMixStream = 0x3F1A;

}  // namespace

TrainingEncounters::TrainingEncounters(const TrainConfig& config) : config_(config) {
  if (config.source.kind != EncounterSourceKind::kUniform) {
    model_ = std::make_unique<llcem::Model>(llcem::load_model(llcem::default_model_path()));
    llcem_ = std::make_unique<llcem::LlcemSource>(*model_, llcem::LlcemConfig{}, config.dynamics);
  }
}

Encounter TrainingEncounters::draw(std::uint64_t seed, std::uint64_t id) const {
  bool from_llcem = config_.source.kind == EncounterSourceKind::kLlcem;
  if (config_.source.kind == EncounterSourceKind::kMix) {
    CounterRng choose(seed ^ kMixStream, id);
    from_llcem = choose.uniform() < config_.source.llcem_share;
  }
  if (!from_llcem) {
    return draw_uniform_encounter(config_.encounters, config_.dynamics, seed, id);
  }
  // The mixture's NMAC-cell share is the training NMAC rate (cell draws are NMACs by
  // construction; the model's own, about 0.3 %, come on top). Training flies the draws as they
  // come: the likelihood weights only matter to metrics.
  return llcem_->draw(seed, id, 1.0 - config_.source.nmac_rate).encounter;
}

Encounter TrainingEncounters::draw_playable(std::uint64_t seed, std::uint64_t& id) const {
  constexpr int kMaxOverAtStart = 1000;
  for (int attempt = 0; attempt < kMaxOverAtStart; ++attempt) {
    Encounter e = draw(seed, id++);
    if (!EncounterRun(e, config_.dynamics).done()) {
      return e;
    }
  }
  throw std::runtime_error("training: " + std::to_string(kMaxOverAtStart) +
                           " encounters in a row were over before their first decision (an NMAC "
                           "at the start, or no duration); check the training config's encounters");
}

}  // namespace acas::offline
