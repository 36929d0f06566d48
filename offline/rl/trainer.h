// `acas train`: double DQN on encounters from the uniform generator, many environments stepped in
// lockstep, multithreaded, deterministic for a given seed and thread count, with checkpoints so
// that a killed run resumes where its last checkpoint left it.
//
// A run directory holds config.json (the resolved config), log.jsonl (one JSON object per line:
// "train" lines every log_every_steps, "eval" lines at each evaluation), checkpoint.bin and, at
// the end, model.fmlp (the float model, schemas/float_model.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "offline/model/float_mlp.h"
#include "offline/rl/train_config.h"

namespace acas::offline {

// The network a config asks for, before training: 25 inputs normalised from the ranges of
// schemas/observation.md, the hidden widths, 9 Q-values.
FloatMlp initial_network(const TrainConfig& config);

struct TrainStatus {
  std::uint64_t steps = 0;
  std::uint64_t total_steps = 0;
  std::uint64_t updates = 0;
  std::uint64_t episodes = 0;
  double epsilon = 0.0;
  double loss = 0.0;         // mean over the last log interval
  double steps_per_s = 0.0;  // this process, since it started or resumed
  // Over the last finished training episodes (exploring policy).
  double recent_nmac = 0.0;
  double recent_alert = 0.0;
  double recent_reversal = 0.0;
  nlohmann::json last_eval;  // the latest "eval" log line, or null
};

class Trainer {
 public:
  // Creates the run directory if needed. If it holds a checkpoint, the run resumes from it
  // (resumed() is true); a checkpoint from another config is refused with a message naming
  // both config hashes. Throws std::runtime_error.
  Trainer(const TrainConfig& config, std::filesystem::path run_dir);
  ~Trainer();
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  bool resumed() const;
  std::uint64_t steps() const;

  // Trains until total_steps (or `stop` becomes true: then a checkpoint is written first, and
  // a later Trainer on the same directory continues). on_status is called after every iteration.
  // Returns true when the run is complete and model.fmlp is written.
  bool run(const std::function<void(const TrainStatus&)>& on_status,
           const std::atomic<bool>* stop = nullptr);

  const FloatMlp& model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace acas::offline
