// What every encounter source (the uniform generator, the LLCEM sampler in offline/llcem) shares:
// flying an aircraft on its own commands exactly as the closed loop does, and turning a stream of
// candidates into a set, stratified by nominal NMAC or not (schemas/encounters.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "offline/sim/dynamics.h"
#include "offline/sim/encounter.h"

namespace acas::offline {

// Flies an aircraft on its own commands for `substeps_total` substeps from t = 0, as EncounterRun
// integrates them, and returns the state reached.
AircraftState fly(AircraftState state, const std::vector<CommandSegment>& commands,
                  std::uint64_t substeps_total, const DynamicsConfig& dynamics);

struct GeneratedSet {
  std::vector<Encounter> encounters;
  std::uint64_t candidates = 0;               // ids drawn
  std::uint64_t nominal_nmac_candidates = 0;  // of them, with a nominal NMAC
  // The source's own probability of a nominal NMAC, estimated from every candidate drawn and its
  // importance ratio: the plain share when candidates come from the source's distribution.
  double nominal_nmac_probability = 0.0;
};

// Candidate `id` of a source, with nominal_nmac set and weight = p(x) / q(x), the ratio of the
// source's own density to the density it was drawn from (1 when drawn from the source itself).
// Called from several threads at once; a function of id alone.
using DrawCandidate = std::function<Encounter(std::uint64_t id)>;

struct SetRequest {
  std::size_t count = 0;
  std::optional<double> nominal_nmac_fraction;  // absent: ids 0 .. count-1, weights as drawn
  unsigned threads = 0;
  double max_candidates_per_encounter = 100.0;
  // For the error when a stratum cannot be filled: the source's name and what to change.
  std::string source = "encounters";
  std::string advice = "change the fraction";
};

// `count` encounters. With a fraction f, ids are drawn in order and each kept while its stratum
// (nominal NMAC or not) still has room, until round(f * count) have an NMAC and the rest do not.
// Each kept encounter k of stratum s gets the weight count * (R_s / R) * r_k / (sum of r over the
// kept encounters of s), where r is the candidate's drawn weight and R_s, R sum r over every
// candidate drawn (of s, of both): the stratum's estimated share divided by its share in the
// set, so weighted metrics estimate the source's own distribution. Throws std::runtime_error
// naming the source and the advice if a stratum cannot be filled within
// max_candidates_per_encounter * count draws.
GeneratedSet generate_stratified_set(const DrawCandidate& draw, const SetRequest& request);

}  // namespace acas::offline
