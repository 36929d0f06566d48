#include "offline/llcem/generator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "offline/common/atomic_file.h"
#include "offline/common/digest.h"
#include "offline/common/provenance_path.h"
#include "offline/sim/closed_loop.h"

namespace acas::offline::llcem {

namespace {

// A candidate the model cannot place (no closest approach), or that no one flies (below ground,
// inside an NMAC from the start), is drawn again from the same stream; one in a thousand is
// already far more than the model gives, a hundred in a row is a broken model or dynamics config.
constexpr int kMaxAttempts = 100;
// Rounding of the raised speed limit, so that a set records a round number.
constexpr double kSpeedLimitStepFtS = 100.0;

}  // namespace

const char* to_string(NmacMethod method) {
  switch (method) {
    case NmacMethod::kLikelihoodWeighting:
      return "weighting";
    case NmacMethod::kRejection:
      return "rejection";
  }
  return "unknown";
}

NmacMethod nmac_method_from_string(std::string_view text) {
  if (text == "weighting") {
    return NmacMethod::kLikelihoodWeighting;
  }
  if (text == "rejection") {
    return NmacMethod::kRejection;
  }
  throw std::invalid_argument("NMAC method '" + std::string(text) +
                              "': give weighting (likelihood weighting) or rejection");
}

nlohmann::json to_json(const LlcemConfig& c) {
  return {{"dirichlet_prior", c.sampler.dirichlet_prior},
          {"duration_s", c.sampler.duration_s},
          {"tca_s", c.tca_s},
          {"nmac_method", to_string(c.nmac_method)}};
}

LlcemSource::LlcemSource(const Model& model, const LlcemConfig& config,
                         const DynamicsConfig& dynamics)
    : config_(config),
      dynamics_(dynamics),
      sampler_(model, config.sampler),
      roles_(find_roles(model)),
      nmac_cell_{Clamp{roles_.vmd, 0}, Clamp{roles_.hmd, 0}} {
  if (config.tca_s >= config.sampler.duration_s) {
    throw std::invalid_argument("tca_s (" + std::to_string(config.tca_s) +
                                ") must lie before the end of the encounter (duration_s " +
                                std::to_string(config.sampler.duration_s) + ")");
  }
  if (dynamics.substeps == 0) {
    throw std::invalid_argument("substeps must be at least 1");
  }
}

double LlcemSource::model_share(std::optional<double> fraction) const {
  if (!fraction || config_.nmac_method == NmacMethod::kRejection) {
    return 1.0;
  }
  return std::clamp(1.0 - *fraction, kMinModelShare, 1.0);
}

LlcemDraw LlcemSource::draw(std::uint64_t seed, std::uint64_t id, double model_share) const {
  CounterRng rng(seed, id);
  Redraws redrawn;
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    LlcemDraw d;
    d.from_nmac_cell = model_share < 1.0 && !rng.bernoulli(model_share);
    d.sample = d.from_nmac_cell ? sampler_.sample(rng, nmac_cell_) : sampler_.sample(rng);
    if (d.from_nmac_cell && d.sample.likelihood <= 0.0) {
      continue;
    }
    std::optional<Encounter> e =
        to_encounter(d.sample, sampler_, roles_, config_.tca_s, dynamics_, rng, d.tca);
    if (!e) {
      ++redrawn.no_closest_approach;
      continue;
    }
    if (d.tca.lowest_up_ft < 0.0) {
      ++redrawn.below_ground;
      continue;
    }
    if (EncounterRun(*e, dynamics_).state().nmac) {
      ++redrawn.nmac_at_start;
      continue;
    }
    // p / q for q = share * p + (1 - share) * q_cell, where q_cell = p * [in the cell] / L and
    // L is the probability of the cell's bins given their parents, whichever way x was drawn.
    const bool in_cell = d.sample.bins[roles_.vmd] == 0 && d.sample.bins[roles_.hmd] == 0;
    double cell_ratio = 0.0;
    if (in_cell && model_share < 1.0) {
      const double likelihood = sampler_.probability(roles_.vmd, d.sample.bins, 0) *
                                sampler_.probability(roles_.hmd, d.sample.bins, 0);
      cell_ratio = (1.0 - model_share) / likelihood;
    }
    e->id = id;
    e->weight = 1.0 / (model_share + cell_ratio);
    e->nominal_nmac = unequipped_nmac(*e, dynamics_);
    d.encounter = std::move(*e);
    d.redrawn = redrawn;
    return d;
  }
  throw std::runtime_error(
      "LLCEM encounter " + std::to_string(id) + " of seed " + std::to_string(seed) + ": " +
      std::to_string(kMaxAttempts) + " draws in a row were redrawn (" +
      std::to_string(redrawn.no_closest_approach) +
      " without a closest approach, relative speed at TCA below 1 ft/s; " +
      std::to_string(redrawn.below_ground) + " below 0 ft; " +
      std::to_string(redrawn.nmac_at_start) +
      " inside an NMAC at t = 0); check the model file and the dynamics' speed limits");
}

GeneratedSet LlcemSource::generate(std::size_t count, std::optional<double> fraction,
                                   std::uint64_t seed, unsigned threads,
                                   double max_candidates_per_encounter) const {
  const double share = model_share(fraction);
  SetRequest request;
  request.count = count;
  request.nominal_nmac_fraction = fraction;
  request.threads = threads;
  request.max_candidates_per_encounter = max_candidates_per_encounter;
  request.source = "LLCEM encounters (" + std::string(to_string(config_.nmac_method)) + ")";
  request.advice = config_.nmac_method == NmacMethod::kRejection
                       ? "lower the fraction, or use --nmac-method weighting, which draws NMACs "
                         "from the model's NMAC cell directly"
                       : "lower the fraction; the model's first hmd and vmd bins should lie "
                         "within the NMAC cylinder (500 ft, 100 ft) for weighting to help";
  return generate_stratified_set([&](std::uint64_t id) { return draw(seed, id, share).encounter; },
                                 request);
}

DynamicsConfig llcem_set_dynamics(const Model& model, const SamplerConfig& sampler,
                                  DynamicsConfig dynamics) {
  double reach_kt = 0.0;
  for (const AircraftRoles& a : find_roles(model).aircraft) {
    const std::vector<double>& accel = model.edges[a.accel];
    const double fastest_accel = std::max(std::fabs(accel.front()), std::fabs(accel.back()));
    reach_kt = std::max(reach_kt, model.edges[a.speed].back() + fastest_accel * sampler.duration_s);
  }
  const double reach_ft_s =
      std::ceil(reach_kt * kFtSPerKt / kSpeedLimitStepFtS) * kSpeedLimitStepFtS;
  dynamics.max_speed_ft_s = std::max(dynamics.max_speed_ft_s, reach_ft_s);
  return dynamics;
}

LlcemSet generate_llcem_set(const std::string& model_path, const LlcemConfig& config,
                            const DynamicsConfig& dynamics, std::size_t count,
                            std::optional<double> nominal_nmac_fraction, std::uint64_t seed,
                            unsigned threads) {
  const std::string path = model_path.empty() ? default_model_path().string() : model_path;
  const std::vector<std::uint8_t> bytes = read_file(path);
  const Model model = parse_model(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
  LlcemSet set;
  set.dynamics = llcem_set_dynamics(model, config.sampler, dynamics);
  const LlcemSource source(model, config, set.dynamics);
  set.generated = source.generate(count, nominal_nmac_fraction, seed, threads);
  set.metadata = to_json(config);
  // Sets drawn before these rules lack the field (schemas/encounters.md, "What a set keeps").
  set.metadata["redrawn"] = {"no closest approach", "below 0 ft", "NMAC at t = 0"};
  // The bundled model by its place in the project, not this machine's path: a set made anywhere
  // names the same file, and its SHA-256 checks it.
  set.metadata["model"] = {
      {"path", model_path.empty() ? "data/encounter-models/cor_v1.txt (bundled)"
                                  : provenance_path(model_path)},
      {"sha256", sha256_hex(bytes)}};
  set.metadata["model_share"] = source.model_share(nominal_nmac_fraction);
  set.metadata["nominal_nmac_probability"] = set.generated.nominal_nmac_probability;
  return set;
}

}  // namespace acas::offline::llcem
