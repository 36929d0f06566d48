// `acas encounters generate | info`: encounter set files (schemas/encounters.md).
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <optional>

#include "offline/common/atomic_file.h"
#include "offline/common/progress.h"
#include "offline/common/provenance_path.h"
#include "offline/json_schema/json_schema.h"
#include "offline/llcem/generator.h"
#include "offline/rl/train_config.h"
#include "offline/sim/config_json.h"
#include "offline/sim/encounter_file.h"
#include "offline/sim/uniform_generator.h"
#include "runtime/core/blob/signature.h"
#include "tools/acas/build_info.h"
#include "tools/acas/cli_support.h"
#include "tools/acas/commands.h"

namespace acas::cli {
namespace {

struct GenerateArgs {
  std::string output, config, source = "uniform";
  std::size_t count = 0;
  std::optional<double> fraction;
  std::uint64_t seed = 1;
  unsigned threads = 0;
  // --source llcem
  std::string model, nmac_method = "weighting";
  double dirichlet_prior = 1.0;
};

// The LLCEM source (offline/llcem): the model file, its digest and the sampler's settings go
// into the metadata so that a set names exactly what it was drawn from.
offline::GeneratedSet generate_llcem(const GenerateArgs& a, const offline::DynamicsConfig& dynamics,
                                     nlohmann::json& metadata) {
  offline::llcem::LlcemConfig config;
  config.sampler.dirichlet_prior = a.dirichlet_prior;
  config.nmac_method = offline::llcem::nmac_method_from_string(a.nmac_method);
  offline::llcem::LlcemSet set = offline::llcem::generate_llcem_set(
      a.model, config, dynamics, a.count, a.fraction, a.seed, a.threads);
  metadata["dynamics"] = offline::to_json(set.dynamics);  // speed limit raised for the model
  metadata["llcem"] = std::move(set.metadata);
  return std::move(set.generated);
}

void run_generate(const GenerateArgs& a) {
  // The generator and dynamics sections of a training config, so that an evaluation set can be
  // drawn from exactly the distribution a policy was trained on.
  offline::TrainConfig config;
  if (!a.config.empty()) {
    config = offline::train_config_from_json(
        offline::load_json_config(a.config, offline::train_config_schema()), a.config);
  }
  const bool llcem = a.source == "llcem";
  nlohmann::json metadata = {
      {"generator", a.source},
      {"count", a.count},
      {"nominal_nmac_fraction", a.fraction ? nlohmann::json(*a.fraction) : nlohmann::json(nullptr)},
      {"dynamics", offline::to_json(config.dynamics)},
      {"created_utc", utc_now()},
      {"toolchain", {{"version", kVersion}, {"git_commit", kGitCommit}}},
      {"command", command_line()}};
  if (!a.config.empty()) {
    metadata["config"] = file_reference(a.config);
  }
  offline::GeneratedSet generated;
  if (llcem) {
    generated = generate_llcem(a, config.dynamics, metadata);
  } else {
    generated = offline::generate_uniform_set(config.encounters, config.dynamics, a.count,
                                              a.fraction, a.seed, a.threads);
    metadata["encounters"] = offline::to_json(config.encounters);
  }
  offline::EncounterSet set;
  set.source = llcem ? offline::EncounterSource::kLlcem : offline::EncounterSource::kUniform;
  set.seed = a.seed;
  set.candidates = generated.candidates;
  set.nominal_nmac_candidates = generated.nominal_nmac_candidates;
  set.metadata = std::move(metadata);
  set.encounters = std::move(generated.encounters);
  offline::save_encounter_set(set, a.output);
  std::size_t nmac = 0;
  for (const offline::Encounter& e : set.encounters) {
    nmac += e.nominal_nmac ? 1 : 0;
  }
  std::cout << "wrote " << a.output << ": " << set.encounters.size() << " encounters, " << nmac
            << " with a nominal NMAC, from " << set.candidates << " candidates (seed " << a.seed
            << ")\n";
}

void run_info(const std::string& path) {
  const offline::EncounterSet set = offline::load_encounter_set(path);
  const auto n = set.encounters.size();
  std::size_t nmac = 0;
  double weight = 0;
  std::uint32_t dmin = UINT32_MAX;
  std::uint32_t dmax = 0;
  double segments = 0;
  double own_speed = 0;
  double intruder_speed = 0;
  double range = 0;
  for (const offline::Encounter& e : set.encounters) {
    nmac += e.nominal_nmac ? 1 : 0;
    weight += e.weight;
    dmin = std::min(dmin, e.duration_s);
    dmax = std::max(dmax, e.duration_s);
    segments += static_cast<double>(e.intruder_commands.size());
    own_speed += e.ownship.speed_ft_s;
    intruder_speed += e.intruder.speed_ft_s;
    range += std::hypot(e.intruder.north_ft - e.ownship.north_ft,
                        e.intruder.east_ft - e.ownship.east_ft);
  }
  const double dn = n > 0 ? static_cast<double>(n) : 1.0;
  std::cout << std::setprecision(4) << path << "\n"
            << "  source            " << offline::to_string(set.source) << ", seed " << set.seed
            << "\n"
            << "  encounters        " << n << "\n"
            << "  nominal NMAC      " << nmac << " (" << 100.0 * static_cast<double>(nmac) / dn
            << " % of the set; "
            << 100.0 * static_cast<double>(set.nominal_nmac_candidates) /
                   static_cast<double>(std::max<std::uint64_t>(set.candidates, 1))
            << " % of the " << set.candidates << " candidates drawn)\n";
  // A likelihood-weighted set's candidates are not the model's own distribution; its estimate is.
  if (set.metadata.contains("llcem")) {
    const nlohmann::json& llcem = set.metadata["llcem"];
    const bool stratified = set.metadata.contains("nominal_nmac_fraction") &&
                            !set.metadata["nominal_nmac_fraction"].is_null();
    std::cout << "  model             "
              << llcem.value("model", nlohmann::json::object()).value("path", "?") << " (prior "
              << llcem.value("dirichlet_prior", 0.0)
              << (stratified ? ", NMACs by " + llcem.value("nmac_method", std::string("?")) : "")
              << ")\n"
              << "  model's P(NMAC)   " << llcem.value("nominal_nmac_probability", 0.0)
              << " (nominal, estimated from the candidates and their weights)\n";
  }
  std::cout << "  duration          " << dmin << " .. " << dmax << " s\n"
            << "  mean speeds       ownship " << own_speed / dn << " ft/s, intruder "
            << intruder_speed / dn << " ft/s\n"
            << "  mean start range  " << range / dn << " ft\n"
            << "  intruder commands " << segments / dn << " segments per encounter\n"
            << "  weights sum       " << weight << "\n";
  if (set.metadata.contains("created_utc")) {
    std::cout << "  created           " << set.metadata["created_utc"].get<std::string>();
    if (set.metadata.contains("toolchain")) {
      std::cout << " by acas " << set.metadata["toolchain"].value("version", "?") << " ("
                << set.metadata["toolchain"].value("git_commit", "?") << ")";
    }
    std::cout << "\n";
  }
  if (set.metadata.contains("command")) {
    std::cout << "  command           " << set.metadata["command"].get<std::string>() << "\n";
  }
  if (set.metadata.contains("config")) {
    std::cout << "  config            " << set.metadata["config"].value("path", "?") << " (sha256 "
              << set.metadata["config"].value("sha256", "?") << ")\n";
  }
}

}  // namespace

void add_encounters_commands(CLI::App& app) {
  auto* group = app.add_subcommand("encounters", "Generate and inspect encounter set files");
  group->require_subcommand(1);

  auto* gen = group->add_subcommand(
      "generate", "Draw an encounter set from the uniform generator or the LLCEM");
  auto a = std::make_shared<GenerateArgs>();
  gen->add_option("--source", a->source,
                  "uniform (the paper's generator) or llcem (the MIT LL correlated encounter "
                  "model, data/encounter-models/)")
      ->check(CLI::IsMember({"uniform", "llcem"}))
      ->capture_default_str();
  gen->add_option("--count", a->count, "Encounters in the set")
      ->required()
      ->check(CLI::Range(std::size_t{1}, std::size_t{100'000'000}));
  gen->add_option("--nominal-nmac-fraction", a->fraction,
                  "Stratify: this share with an NMAC if the ownship does nothing (paper: 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  gen->add_option("--seed", a->seed, "Seed: (seed, encounter id) fixes each encounter");
  gen->add_option("--config", a->config,
                  "Training config whose dynamics section (and, for --source uniform, "
                  "encounters section) to use")
      ->check(CLI::ExistingFile);
  gen->add_option("--threads", a->threads, "Threads (0: all)");
  auto* model =
      gen->add_option(
             "--model", a->model,
             "llcem: the model file (default: the bundled data/encounter-models/cor_v1.txt)")
          ->check(CLI::ExistingFile);
  auto* prior =
      gen->add_option("--dirichlet-prior", a->dirichlet_prior,
                      "llcem: pseudo-count added to every table cell (1: the original sampler)")
          ->check(CLI::Range(0.0, 1.0e6))
          ->capture_default_str();
  auto* method =
      gen->add_option("--nmac-method", a->nmac_method,
                      "llcem: how a --nominal-nmac-fraction set finds its NMACs: weighting "
                      "(likelihood weighting) or rejection")
          ->check(CLI::IsMember({"weighting", "rejection"}))
          ->capture_default_str();
  gen->add_option("-o,--output", a->output, "Encounter file to write")->required();
  gen->callback([a, model, prior, method] {
    if (a->source != "llcem" && model->count() + prior->count() + method->count() > 0) {
      throw std::invalid_argument(
          "--model, --dirichlet-prior and --nmac-method apply to --source llcem only");
    }
    run_generate(*a);
  });

  auto* info = group->add_subcommand("info", "Summarise an encounter set file");
  auto path = std::make_shared<std::string>();
  info->add_option("file", *path, "Encounter file")->required()->check(CLI::ExistingFile);
  info->callback([path] { run_info(*path); });
}

}  // namespace acas::cli
