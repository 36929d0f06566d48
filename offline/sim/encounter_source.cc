#include "offline/sim/encounter_source.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "offline/common/parallel.h"

namespace acas::offline {

AircraftState fly(AircraftState state, const std::vector<CommandSegment>& commands,
                  std::uint64_t substeps_total, const DynamicsConfig& dynamics) {
  const double dt = 1.0 / dynamics.substeps;
  for (std::uint64_t k = 0; k < substeps_total; ++k) {
    integrate(state, command_at(commands, static_cast<std::uint32_t>(k / dynamics.substeps)), dt,
              dynamics);
  }
  return state;
}

namespace {

GeneratedSet unstratified(const DrawCandidate& draw, const SetRequest& request) {
  GeneratedSet set;
  set.encounters.resize(request.count);
  parallel_for(request.count, request.threads, [&](std::size_t begin, std::size_t end, unsigned) {
    for (std::size_t i = begin; i < end; ++i) {
      set.encounters[i] = draw(i);
    }
  });
  set.candidates = request.count;
  double weight = 0.0;
  double nmac_weight = 0.0;
  for (const Encounter& e : set.encounters) {
    set.nominal_nmac_candidates += e.nominal_nmac ? 1 : 0;
    weight += e.weight;
    nmac_weight += e.nominal_nmac ? e.weight : 0.0;
  }
  set.nominal_nmac_probability = weight > 0.0 ? nmac_weight / weight : 0.0;
  return set;
}

}  // namespace

GeneratedSet generate_stratified_set(const DrawCandidate& draw, const SetRequest& request) {
  if (!request.nominal_nmac_fraction) {
    return unstratified(draw, request);
  }
  const double f = *request.nominal_nmac_fraction;
  if (!(f >= 0.0 && f <= 1.0)) {
    throw std::invalid_argument("nominal NMAC fraction must be in [0, 1]");
  }
  const std::size_t count = request.count;
  const auto want_nmac = static_cast<std::size_t>(std::llround(f * static_cast<double>(count)));
  const std::size_t want_clear = count - want_nmac;
  const auto limit = static_cast<std::uint64_t>(
      request.max_candidates_per_encounter * static_cast<double>(std::max<std::size_t>(count, 1)));
  GeneratedSet set;
  set.encounters.reserve(count);
  std::size_t have_nmac = 0;
  std::size_t have_clear = 0;
  // Sums of the drawn weights: over every candidate of each stratum, and over those kept.
  double drawn_nmac = 0.0;
  double drawn_clear = 0.0;
  double kept_nmac = 0.0;
  double kept_clear = 0.0;
  // Candidates are drawn in parallel blocks but kept strictly in id order, so the set is the
  // same for any thread count.
  constexpr std::size_t kBlock = 4096;
  std::vector<Encounter> block(kBlock);
  std::uint64_t next_id = 0;
  while (have_nmac < want_nmac || have_clear < want_clear) {
    if (next_id >= limit) {
      throw std::runtime_error(
          request.source + ": after " + std::to_string(next_id) + " candidates only " +
          std::to_string(have_nmac) + " of " + std::to_string(want_nmac) + " nominal-NMAC and " +
          std::to_string(have_clear) + " of " + std::to_string(want_clear) +
          " other encounters were found; this source rarely gives the requested kind: " +
          request.advice);
    }
    const std::uint64_t first = next_id;
    parallel_for(kBlock, request.threads, [&](std::size_t begin, std::size_t end, unsigned) {
      for (std::size_t i = begin; i < end; ++i) {
        block[i] = draw(first + i);
      }
    });
    for (std::size_t i = 0; i < kBlock && (have_nmac < want_nmac || have_clear < want_clear); ++i) {
      Encounter& e = block[i];
      ++set.candidates;
      set.nominal_nmac_candidates += e.nominal_nmac ? 1 : 0;
      (e.nominal_nmac ? drawn_nmac : drawn_clear) += e.weight;
      std::size_t& have = e.nominal_nmac ? have_nmac : have_clear;
      if (have < (e.nominal_nmac ? want_nmac : want_clear)) {
        ++have;
        (e.nominal_nmac ? kept_nmac : kept_clear) += e.weight;
        set.encounters.push_back(std::move(e));
      }
    }
    next_id = first + kBlock;
  }
  const double drawn = drawn_nmac + drawn_clear;
  set.nominal_nmac_probability = drawn > 0.0 ? drawn_nmac / drawn : 0.0;
  const double n = static_cast<double>(count);
  // Share drawn over share kept, in this order so that drawn weights of 1 (a source sampled
  // from itself) give the stratum's candidate share divided by the requested fraction.
  const double nmac_scale = kept_nmac > 0.0 ? (drawn_nmac / drawn) / (kept_nmac / n) : 0.0;
  const double clear_scale = kept_clear > 0.0 ? (drawn_clear / drawn) / (kept_clear / n) : 0.0;
  for (Encounter& e : set.encounters) {
    e.weight *= e.nominal_nmac ? nmac_scale : clear_scale;
  }
  return set;
}

}  // namespace acas::offline
