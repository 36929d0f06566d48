// Where a training run's episodes come from (schemas/train.schema.json `encounter_source`): the
// paper's uniform generator; the LLCEM, enriched in NMACs by drawing a share of the episodes from
// the model's NMAC cell (the training NMAC rate, which the paper names as the likely cause of its
// over-alerting agents and leaves as future work); or a mix of the two. Episode `id` of stream
// `seed` is a function of (seed, id) alone, so a resumed run redraws the same encounter.
#pragma once

#include <cstdint>
#include <memory>

#include "offline/llcem/generator.h"
#include "offline/rl/train_config.h"
#include "offline/sim/encounter.h"

namespace acas::offline {

class TrainingEncounters {
 public:
  // Reads the bundled LLCEM when the source needs it. Throws std::runtime_error if it cannot.
  explicit TrainingEncounters(const TrainConfig& config);

  Encounter draw(std::uint64_t seed, std::uint64_t id) const;

  // The first draw from `id` on that is not over before its first decision, and `id` moved past
  // it: such a draw leaves no transition to learn from (the LLCEM source redraws those that
  // start inside an NMAC itself, and uniform starts lie 2000 ft apart). Throws
  // std::runtime_error after 1,000 such draws in a row (a config whose encounters all end at
  // once).
  Encounter draw_playable(std::uint64_t seed, std::uint64_t& id) const;

 private:
  TrainConfig config_;
  std::unique_ptr<llcem::Model> model_;  // the source keeps a reference: a stable address
  std::unique_ptr<llcem::LlcemSource> llcem_;
};

}  // namespace acas::offline
