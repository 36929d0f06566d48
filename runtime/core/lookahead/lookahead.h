// The "remain well clear" look-ahead (README.md here). Besides the intruder as the tracks show it
// now, the network also judges it as it will be `horizon_s` seconds ahead if both aircraft keep
// their velocities, and the multi-threat rule takes the two rows as it takes two threats: the
// advisory must be acceptable against the encounter now and against where it is heading. The
// horizon is part of the signed blob (schemas/blob.md, header `lookahead_s`), so a network flies
// with the look-ahead it was certified with; 0 turns it off and the cycle is the one-row cycle
// bit for bit. The offline evaluator builds its rows through this code too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "runtime/core/advisory/advisory_state.h"
#include "runtime/core/config/capacities.h"
#include "runtime/core/obs/observation.h"

namespace acas::lookahead {

// Longest horizon a blob may carry: beyond a minute a straight-line projection says little, and
// the observation's own horizon (obs::kMaxTauS) is two.
inline constexpr std::uint8_t kMaxHorizonS = 60;
// Rows per intruder: now, then (with a horizon) ahead.
constexpr std::size_t rows_per_intruder(std::uint8_t horizon_s) {
  return horizon_s == 0 ? 1 : config::kMaxRowsPerIntruder;
}

// The track `horizon_s` seconds ahead, both aircraft on straight lines: the relative position
// moves by the relative velocity; the velocities stay. The relative position is clamped to the
// observation's valid range (an intruder that far is no threat, and a clamped row keeps the cycle
// from refusing a track that is valid now). One multiply and one add per axis, built with
// -ffp-contract=off like the observation builder: the same bits on every CPU.
obs::IntruderTrack project(const obs::OwnshipState& own, const obs::IntruderTrack& track,
                           std::uint8_t horizon_s);

// Writes rows_per_intruder(horizon_s) observations of `track` into `out`, row after row: now,
// then (with a horizon) ahead. On a status other than kOk `out` is partly written and must not be
// used; the track as it is now decides the status (obs::build_observation).
obs::ObsStatus build_rows(const obs::OwnshipState& own, const obs::IntruderTrack& track,
                          const advisory::AdvisoryState& advisory, std::uint8_t horizon_s,
                          std::span<float> out);

}  // namespace acas::lookahead
