// The policy plot (the paper's figure): a top-down grid of intruder positions around the ownship,
// the rest of the encounter state held fixed, each cell coloured by the advisory the policy
// issues there. Every cell's observation is built by the flight code's own observation builder
// from bus-rounded states, so the picture shows what the flight computer would do.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "offline/eval/policy.h"
#include "offline/plot/canvas.h"
#include "runtime/core/advisory/advisory_state.h"

namespace acas::offline::plot {

// The fixed part of the encounter; the intruder's horizontal position is what the grid varies.
struct PolicyPlotState {
  double range_ft = 8000.0;  // half-width of the square, ft
  std::size_t cells = 160;   // per side
  double own_speed_ft_s = 200.0;
  double intruder_speed_ft_s = 200.0;
  double relative_heading_deg = 180.0;  // intruder track minus ownship track, clockwise
  double relative_altitude_ft = 0.0;    // intruder above (+)
  double own_vz_ft_s = 0.0;
  double intruder_vz_ft_s = 0.0;
  std::uint8_t previous_action = advisory::kClearOfConflict;
  unsigned alert_seconds = 0;
};

// Throws std::invalid_argument naming the first field out of its domain.
void validate(const PolicyPlotState& state);

// The advisory state the observation's previous-advisory features come from: `previous_action`
// issued for `alert_seconds` cycles (once at least, when it is an alert).
advisory::AdvisoryState advisory_state_for(const PolicyPlotState& state);

// Cell value where the observation builder refuses the state (drawn as "no observation").
inline constexpr std::uint8_t kNoAction = 0xFF;

struct PolicyGrid {
  std::size_t cells = 0;
  double range_ft = 0.0;
  // Row-major, cells x cells: row 0 is the farthest ahead, column 0 the farthest left.
  std::vector<std::uint8_t> actions;

  std::uint8_t at(std::size_t row, std::size_t col) const { return actions[row * cells + col]; }
  // Centre of a cell, ft: ahead of the ownship (+x) and to its right (+y).
  double ahead_ft(std::size_t row) const;
  double right_ft(std::size_t col) const;
};

// The observation of an intruder `ahead_ft` ahead and `right_ft` to the right of the ownship
// (which flies north), built as the flight code builds it; false where the builder refuses it.
bool cell_observation(const PolicyPlotState& state, const advisory::AdvisoryState& advisory,
                      double ahead_ft, double right_ft, std::span<float> out);

// Every cell's advisory, the cells batched through the policy.
PolicyGrid compute_policy_grid(const PolicyFactory& policy, const PolicyPlotState& state);

// The fixed colour of each advisory (a colour-blind-safe palette, COC light grey).
Rgb action_colour(std::uint8_t action);

struct PolicyPlotResult {
  PolicyGrid grid;
  Rect plot_area;  // pixels of the grid in the image; cell (r, c) is a cells-th of it each way
};

// Computes the grid and draws it to `path` (.png or .svg), with axes, legend and a title made of
// `title` and the fixed state. Throws on a bad state, extension or write failure.
PolicyPlotResult render_policy_plot(const PolicyFactory& policy, const PolicyPlotState& state,
                                    const std::string& title, const std::filesystem::path& path,
                                    int width = 900, int height = 760);

}  // namespace acas::offline::plot
