// LLCEM encounters as a source of encounter sets: candidate `id` of stream `seed` is drawn from
// the model (or, for NMAC-rich sets, from a mixture that also draws from the model's NMAC cell by
// likelihood weighting), turned into an Encounter, labelled by flying it unequipped, and the set
// is stratified like the uniform source's (schemas/encounters.md, "LLCEM source").
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "offline/llcem/model.h"
#include "offline/llcem/sampler.h"
#include "offline/llcem/trajectory.h"
#include "offline/sim/encounter_source.h"

namespace acas::offline::llcem {

// How NMAC-rich sets get their NMACs (SPEC 4.5): rejection draws from the model alone and keeps
// what comes (about 0.3 % are NMACs); likelihood weighting also draws candidates with hmd and vmd
// clamped to their first bins, the NMAC cylinder, weighted by the probability of those bins.
enum class NmacMethod : std::uint8_t { kLikelihoodWeighting, kRejection };
const char* to_string(NmacMethod method);
// "weighting" or "rejection"; throws std::invalid_argument otherwise.
NmacMethod nmac_method_from_string(std::string_view text);

struct LlcemConfig {
  SamplerConfig sampler;  // Dirichlet prior, T = 50 s
  std::uint32_t tca_s = 40;
  NmacMethod nmac_method = NmacMethod::kLikelihoodWeighting;
};
nlohmann::json to_json(const LlcemConfig& config);

// Why draws of one candidate were thrown away before the one kept (schemas/encounters.md, "What
// a set keeps"): each is redrawn from the same stream.
struct Redraws {
  std::uint32_t no_closest_approach = 0;  // relative speed at TCA below 1 ft/s (SPEC 4.3)
  std::uint32_t below_ground = 0;         // an aircraft below 0 ft on its own commands
  std::uint32_t nmac_at_start = 0;        // inside the NMAC cylinder at t = 0
};

struct LlcemDraw {
  Encounter encounter;  // nominal_nmac set, weight p / q
  Sample sample;
  TcaGeometry tca;
  bool from_nmac_cell = false;  // drawn with hmd and vmd clamped
  Redraws redrawn;
};

class LlcemSource {
 public:
  // Keeps a reference to `model`. Throws std::invalid_argument for a bad config (TCA not inside
  // the duration, a bad prior) or a model that lacks the variables an encounter needs.
  LlcemSource(const Model& model, const LlcemConfig& config, const DynamicsConfig& dynamics);

  // Candidate `id` of stream `seed`, a function of (seed, id, model_share) alone. With
  // probability model_share it comes from the model itself, otherwise from its NMAC cell; its
  // weight is p / q for that mixture q. Draws that SPEC 4.3 rejects (no closest approach), that
  // fly an aircraft below ground or start inside an NMAC, and NMAC-cell draws the model gives
  // probability 0 are redrawn from the same stream: the candidates are the mixture conditioned
  // on none of these, and p / q (unchanged) re-weights them to the model conditioned alike.
  LlcemDraw draw(std::uint64_t seed, std::uint64_t id, double model_share = 1.0) const;

  // The mixture's model share for a set: 1 without a fraction or by rejection, else 1 - f (at
  // least kMinModelShare, so every NMAC the model can give stays reachable with a bounded
  // weight), which makes about a share f of the candidates NMACs.
  double model_share(std::optional<double> nominal_nmac_fraction) const;
  static constexpr double kMinModelShare = 0.05;

  // generate_stratified_set over draw(seed, id, model_share(fraction)).
  GeneratedSet generate(std::size_t count, std::optional<double> nominal_nmac_fraction,
                        std::uint64_t seed, unsigned threads,
                        double max_candidates_per_encounter = 100.0) const;

  const Sampler& sampler() const { return sampler_; }
  const Roles& roles() const { return roles_; }
  const LlcemConfig& config() const { return config_; }

 private:
  LlcemConfig config_;
  DynamicsConfig dynamics_;
  Sampler sampler_;
  Roles roles_;
  std::array<Clamp, 2> nmac_cell_;
};

// The dynamics an LLCEM set is drawn and flown under: `dynamics` with max_speed_ft_s raised, if
// below, to the fastest ground speed the model can ask for (its top speed edge plus its largest
// acceleration over the whole duration, rounded up to 100 ft/s; 1500 for cor_v1), so that its top
// speed bins fly as sampled. Throws std::invalid_argument as find_roles.
DynamicsConfig llcem_set_dynamics(const Model& model, const SamplerConfig& sampler,
                                  DynamicsConfig dynamics);

// An LLCEM set as `acas encounters generate --source llcem` and a study's generated evaluation
// set both make it: the model file read (`model_path`, empty for the bundled one), the set drawn
// under llcem_set_dynamics, those dynamics (the set's metadata must record them: every tool flies
// a set under its recorded dynamics), and the metadata's "llcem" object (schemas/encounters.md:
// the model by name and SHA-256, the sampler's settings, the redraw rules, the mixture's model
// share, the nominal NMAC probability).
struct LlcemSet {
  GeneratedSet generated;
  DynamicsConfig dynamics;
  nlohmann::json metadata;
};
LlcemSet generate_llcem_set(const std::string& model_path, const LlcemConfig& config,
                            const DynamicsConfig& dynamics, std::size_t count,
                            std::optional<double> nominal_nmac_fraction, std::uint64_t seed,
                            unsigned threads);

}  // namespace acas::offline::llcem
