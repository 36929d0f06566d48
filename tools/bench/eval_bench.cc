// Evaluation throughput: an encounter set flown closed-loop (offline::fly_encounters) with the
// paper's network, 25 -> 7 x 512 -> 9, through the int8 runtime engine, beside two baselines on
// the same set and threads: `unequipped` (never alerts: simulation, observation and advisory
// state only, no network) and `float` (the float network through Eigen).
//
//   eval_bench --encounters=SET.enc [--threads=2] [--write-model=M.fmlp] [benchmark flags]
//
// The network is initial_network() of a 7 x 512 config: random He-uniform weights, so its
// advisories are arbitrary; the work per decision (eight layers, every encounter flown to its
// end) does not depend on the weights. It is quantized as `acas eval` does (calibrated on the
// observations the float policy meets in the first 500 encounters, default QuantizeOptions);
// that setup is timed once and reported in the context, not in the benchmark rows.
// One iteration is one whole pass over the set: items_per_second = encounters/s.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "offline/eval/evaluate.h"
#include "offline/eval/policy.h"
#include "offline/model/float_model_file.h"
#include "offline/quantize/quantize.h"
#include "offline/rl/train_config.h"
#include "offline/rl/trainer.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "runtime/core/mlp/dispatch.h"
#include "tools/bench/bench_flags.h"

namespace {

using acas::bench::take_flag;
using acas::offline::Encounter;
using acas::offline::EncounterOutcome;
using acas::offline::FlyOptions;
using acas::offline::PolicyFactory;

constexpr std::size_t kCalibrationEncounters = 500;  // the `acas eval` default

void bm_fly(benchmark::State& state, const std::vector<Encounter>* encounters,
            const PolicyFactory* policy, FlyOptions options) {
  options.threads = static_cast<unsigned>(state.range(0));
  std::vector<EncounterOutcome> outcomes;
  for (auto _ : state) {
    outcomes = acas::offline::fly_encounters(*encounters, *policy, options);
    benchmark::DoNotOptimize(outcomes.data());
  }
  double decisions = 0;
  double alerts = 0;
  double nmacs = 0;
  for (const EncounterOutcome& o : outcomes) {
    decisions += o.seconds_flown;
    alerts += o.alert ? 1 : 0;
    nmacs += o.nmac ? 1 : 0;
  }
  const auto n = static_cast<double>(outcomes.size());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(outcomes.size()));
  state.counters["encounters"] = n;
  // One decision per encounter and flown second: what the policy was asked for.
  state.counters["decisions_per_s"] =
      benchmark::Counter(decisions, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["p_alert"] = alerts / n;
  state.counters["p_nmac"] = nmacs / n;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string set_path = take_flag(argc, argv, "encounters", "");
  const int threads = std::atoi(take_flag(argc, argv, "threads", "2").c_str());
  const std::string model_out = take_flag(argc, argv, "write-model", "");
  benchmark::Initialize(&argc, argv);
  if (set_path.empty() || threads < 1) {
    std::cerr << "usage: eval_bench --encounters=SET.enc [--threads=N (>= 1, default 2)] "
                 "[--write-model=M.fmlp] [benchmark flags]\n";
    return 2;
  }
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }

  const acas::offline::EncounterSet set = acas::offline::load_encounter_set(set_path);
  FlyOptions options;
  options.dynamics = acas::offline::generation_dynamics(set);

  acas::offline::TrainConfig config;
  config.hidden = std::vector<std::uint16_t>(7, 512);
  const acas::offline::FloatMlp model = acas::offline::initial_network(config);
  if (!model_out.empty()) {
    acas::offline::save_float_model(model, model_out);
  }

  const acas::mlp::KernelOps* kernel = nullptr;
  if (acas::mlp::select_kernel("", acas::mlp::detect_cpu_features(), &kernel) !=
      acas::mlp::DispatchStatus::kOk) {
    std::cerr << "no int8 kernel runs on this CPU\n";
    return 1;
  }
  const PolicyFactory float_policy = acas::offline::float_policy(model);
  const auto start = std::chrono::steady_clock::now();
  FlyOptions calibration_options = options;
  calibration_options.threads = static_cast<unsigned>(threads);
  const Eigen::MatrixXf calibration = acas::offline::collect_observations(
      set.encounters, float_policy, calibration_options, kCalibrationEncounters);
  const acas::offline::QuantizedModel quantized = acas::offline::quantize(model, calibration, {});
  const double setup_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const PolicyFactory int8_policy = acas::offline::int8_policy(quantized, *kernel);
  const PolicyFactory unequipped = acas::offline::unequipped_policy();

  benchmark::AddCustomContext("encounter_set", set_path);
  benchmark::AddCustomContext("encounters", std::to_string(set.encounters.size()));
  benchmark::AddCustomContext("network", "25 -> 7 x 512 -> 9, random weights (initial_network)");
  benchmark::AddCustomContext("int8_kernel", acas::mlp::to_string(kernel->id));
  benchmark::AddCustomContext("calibration_observations", std::to_string(calibration.cols()));
  benchmark::AddCustomContext("calibrate_and_quantize_s", std::to_string(setup_s));

  const struct {
    std::string name;
    const PolicyFactory* policy;
  } runs[] = {{"eval/unequipped", &unequipped},
              {std::string("eval/int8/") + acas::mlp::to_string(kernel->id), &int8_policy},
              {"eval/float", &float_policy}};
  for (const auto& run : runs) {
    benchmark::RegisterBenchmark(run.name.c_str(), bm_fly, &set.encounters, run.policy, options)
        ->ArgName("threads")
        ->Arg(threads)
        ->Iterations(1)
        ->UseRealTime()
        ->Unit(benchmark::kSecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
