// A picture of an encounter set, so that a person can look at what a generator draws: the first
// encounters of a set in a grid, each as a top-down view of both tracks (north up) over an
// altitude-against-time view, flown unequipped under the set's dynamics.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "offline/plot/canvas.h"
#include "offline/sim/dynamics.h"
#include "offline/sim/encounter.h"

namespace acas::offline::plot {

// One aircraft flying its own commands (the ownship never alerting), its state at every whole
// second 0 .. duration_s, without stopping at an NMAC.
std::vector<AircraftState> flown_track(const AircraftState& start,
                                       const std::vector<CommandSegment>& commands,
                                       std::uint32_t duration_s, const DynamicsConfig& dynamics);

struct EncounterPlotResult {
  std::size_t drawn = 0;
  int width = 0, height = 0;
  Rect first_cell_top_down{};  // where the first encounter's top-down view lies, in pixels
};

inline constexpr Rgb kOwnshipColour = rgb_hex(0x0072B2);   // Okabe & Ito blue
inline constexpr Rgb kIntruderColour = rgb_hex(0xD55E00);  // vermillion

// Draws the first min(count, encounters.size()) encounters to `path` (.png or .svg). Throws
// std::invalid_argument for an empty selection or an unknown extension.
EncounterPlotResult render_encounter_plot(const std::vector<Encounter>& encounters,
                                          const DynamicsConfig& dynamics, std::size_t count,
                                          const std::string& title,
                                          const std::filesystem::path& path);

}  // namespace acas::offline::plot
