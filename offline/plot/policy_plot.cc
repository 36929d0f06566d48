#include "offline/plot/policy_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "runtime/core/advisory/actions.h"
#include "runtime/core/obs/observation.h"

namespace acas::offline::plot {

namespace {

constexpr std::size_t kMaxCells = 2000;

// Paul Tol's "muted" scheme (distinct under the common colour-vision deficiencies): climbs cool,
// descents warm, turns green / purple, COC the pale grey that lets the alerts stand out.
constexpr std::array<std::uint32_t, advisory::kActionCount> kPalette = {
    0x88CCEE,  // CLIMB-LEFT
    0x332288,  // CLIMB
    0x44AA99,  // CLIMB-RIGHT
    0x117733,  // LEFT
    0xDDDDDD,  // COC
    0xAA4499,  // RIGHT
    0xCC6677,  // DESCEND-LEFT
    0x882255,  // DESCEND
    0xDDCC77,  // DESCEND-RIGHT
};
constexpr Rgb kNoActionColour = rgb_hex(0xFFFFFF);

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument("policy plot: " + what);
  }
}

bool finite_within(double x, double limit) {
  return std::isfinite(x) && std::fabs(x) <= limit;
}

std::string number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string state_line(const PolicyPlotState& s, const advisory::AdvisoryState& adv) {
  std::ostringstream out;
  out << "own " << number(s.own_speed_ft_s) << " ft/s, vz " << number(s.own_vz_ft_s)
      << "  |  intruder " << number(s.intruder_speed_ft_s) << " ft/s, vz "
      << number(s.intruder_vz_ft_s) << ", rel. heading " << number(s.relative_heading_deg)
      << "\u00B0, rel. altitude " << number(s.relative_altitude_ft) << " ft  |  previous "
      << advisory::action_name(adv.previous_action()) << ", alert " << adv.alert_seconds() << " s";
  return out.str();
}

// An arrow from (x, y) of `length` px pointing along `heading_deg` (clockwise from up the page).
void arrow(Canvas& canvas, double x, double y, double length, double heading_deg, Rgb colour) {
  const double h = heading_deg * std::numbers::pi / 180.0;
  const double dx = std::sin(h);
  const double dy = -std::cos(h);
  const double tx = x + dx * length;
  const double ty = y + dy * length;
  canvas.line(x, y, tx - dx * 6.0, ty - dy * 6.0, colour, 2.0);
  cairo_t* cr = canvas.context();
  cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
  cairo_move_to(cr, tx, ty);
  cairo_line_to(cr, tx - dx * 9.0 - dy * 5.0, ty - dy * 9.0 + dx * 5.0);
  cairo_line_to(cr, tx - dx * 9.0 + dy * 5.0, ty - dy * 9.0 - dx * 5.0);
  cairo_close_path(cr);
  cairo_fill(cr);
}

void draw_cells(Canvas& canvas, const PolicyGrid& grid, const Rect& area) {
  cairo_t* cr = canvas.context();
  cairo_save(cr);
  // Crisp cell edges in the PNG (and pixel colours that are exactly the palette's). Each run is
  // stretched half a pixel into the cells drawn after it, so that vector viewers, which
  // antialias every edge, show no hairline seams; the later cell paints over the overlap.
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  const double cw = area.w / static_cast<double>(grid.cells);
  const double ch = area.h / static_cast<double>(grid.cells);
  for (std::size_t r = 0; r < grid.cells; ++r) {
    const double y = area.y + static_cast<double>(r) * ch;
    const double h = ch + (r + 1 < grid.cells ? 0.5 : 0.0);
    std::size_t c0 = 0;
    while (c0 < grid.cells) {
      const std::uint8_t a = grid.at(r, c0);
      std::size_t c1 = c0 + 1;
      while (c1 < grid.cells && grid.at(r, c1) == a) {
        ++c1;
      }
      const double x = area.x + static_cast<double>(c0) * cw;
      const double w = static_cast<double>(c1 - c0) * cw + (c1 < grid.cells ? 0.5 : 0.0);
      canvas.fill_rect({x, y, w, h}, a == kNoAction ? kNoActionColour : action_colour(a));
      c0 = c1;
    }
  }
  cairo_restore(cr);
}

void draw_axes(Canvas& canvas, const PolicyGrid& grid, const Rect& area) {
  const double range = grid.range_ft;
  double step = 1.0;
  const std::vector<double> ticks = nice_ticks(-range, range, 8, &step);
  const TextStyle tick_x{.size = 11.0, .colour = kInk, .h = HAlign::kCenter, .v = VAlign::kTop};
  const TextStyle tick_y{.size = 11.0, .colour = kInk, .h = HAlign::kRight, .v = VAlign::kMiddle};
  for (const double t : ticks) {
    const double px = area.x + (t + range) / (2.0 * range) * area.w;
    const double py = area.y + (range - t) / (2.0 * range) * area.h;
    canvas.line(px, area.y + area.h, px, area.y + area.h + 5.0, kInk, 1.0);
    canvas.text(px, area.y + area.h + 8.0, tick_label(t, step), tick_x);
    canvas.line(area.x - 5.0, py, area.x, py, kInk, 1.0);
    canvas.text(area.x - 8.0, py, tick_label(t, step), tick_y);
  }
  canvas.stroke_rect(area, kInk, 1.0);
  x_axis_title(canvas, area, "right (ft)", 13.0);
  y_axis_title(canvas, area, "ahead (ft)", 13.0);
}

void draw_ownship(Canvas& canvas, const Rect& area) {
  const double x = area.x + area.w / 2.0;
  const double y = area.y + area.h / 2.0;
  cairo_t* cr = canvas.context();
  // An aircraft-like chevron pointing up the page, outlined so it shows on every colour.
  cairo_move_to(cr, x, y - 9.0);
  cairo_line_to(cr, x + 6.5, y + 7.0);
  cairo_line_to(cr, x, y + 3.5);
  cairo_line_to(cr, x - 6.5, y + 7.0);
  cairo_close_path(cr);
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_set_line_width(cr, 1.5);
  cairo_stroke(cr);
}

void draw_legend(Canvas& canvas, const PolicyGrid& grid, const PolicyPlotState& state, double x,
                 double y) {
  std::array<std::size_t, advisory::kActionCount + 1> counts{};
  for (const std::uint8_t a : grid.actions) {
    ++counts[a < advisory::kActionCount ? a : advisory::kActionCount];
  }
  const double total = static_cast<double>(grid.actions.size());
  canvas.text(x, y, "advisory (share of cells)", {.size = 12.0, .colour = kInk, .bold = true});
  y += 26.0;
  const TextStyle label{.size = 12.0, .colour = kInk, .v = VAlign::kMiddle};
  const auto entry = [&](Rgb colour, const std::string& name, std::size_t count) {
    canvas.fill_rect({x, y - 8.0, 16.0, 16.0}, colour);
    canvas.stroke_rect({x, y - 8.0, 16.0, 16.0}, kGrey, 0.75);
    std::ostringstream share;
    share.setf(std::ios::fixed);
    share.precision(1);
    share << 100.0 * static_cast<double>(count) / total << "%";
    canvas.text(x + 24.0, y, name, label);
    canvas.text(x + 178.0, y, share.str(),
                {.size = 12.0, .colour = kGrey, .h = HAlign::kRight, .v = VAlign::kMiddle});
    y += 24.0;
  };
  for (std::uint8_t a = 0; a < advisory::kActionCount; ++a) {
    entry(action_colour(a), advisory::action_name(a), counts[a]);
  }
  if (counts[advisory::kActionCount] > 0) {
    entry(kNoActionColour, "no observation", counts[advisory::kActionCount]);
  }

  // The geometry at a glance: both tracks, relative to the page.
  y += 20.0;
  canvas.text(x, y, "tracks", {.size = 12.0, .colour = kInk, .bold = true});
  y += 62.0;
  arrow(canvas, x + 40.0, y + 22.0, 44.0, 0.0, kInk);
  canvas.text(x + 40.0, y + 32.0 + 12.0, "ownship",
              {.size = 11.0, .colour = kInk, .h = HAlign::kCenter, .v = VAlign::kTop});
  const double h = state.relative_heading_deg * std::numbers::pi / 180.0;
  arrow(canvas, x + 130.0 - 22.0 * std::sin(h), y + 22.0 + 22.0 * std::cos(h), 44.0,
        state.relative_heading_deg, rgb_hex(0xB22222));
  canvas.text(x + 130.0, y + 32.0 + 12.0, "intruder",
              {.size = 11.0, .colour = rgb_hex(0xB22222), .h = HAlign::kCenter, .v = VAlign::kTop});
}

}  // namespace

void validate(const PolicyPlotState& s) {
  require(std::isfinite(s.range_ft) && s.range_ft > 0.0 && s.range_ft <= obs::kMaxAbsPositionFt,
          "range " + number(s.range_ft) + " ft is not in (0, 1e6]");
  require(s.cells >= 1 && s.cells <= kMaxCells,
          "cells " + std::to_string(s.cells) + " is not in 1.." + std::to_string(kMaxCells));
  const double vmax = obs::kMaxAbsVelocityFtS;
  require(finite_within(s.own_speed_ft_s, vmax) && s.own_speed_ft_s >= 0.0,
          "own speed " + number(s.own_speed_ft_s) + " ft/s is not in [0, 2000]");
  require(finite_within(s.intruder_speed_ft_s, vmax) && s.intruder_speed_ft_s >= 0.0,
          "intruder speed " + number(s.intruder_speed_ft_s) + " ft/s is not in [0, 2000]");
  require(finite_within(s.own_vz_ft_s, vmax),
          "own vz " + number(s.own_vz_ft_s) + " ft/s is not in [-2000, 2000]");
  require(finite_within(s.intruder_vz_ft_s, vmax),
          "intruder vz " + number(s.intruder_vz_ft_s) + " ft/s is not in [-2000, 2000]");
  require(finite_within(s.relative_heading_deg, 1e6), "relative heading is not finite");
  require(finite_within(s.relative_altitude_ft, obs::kMaxAbsPositionFt),
          "relative altitude " + number(s.relative_altitude_ft) + " ft is not in [-1e6, 1e6]");
  require(s.previous_action < advisory::kActionCount,
          "previous action " + std::to_string(s.previous_action) + " is not in 0..8");
  require(s.alert_seconds <= advisory::AdvisoryState::kMaxAlertSeconds,
          "alert seconds " + std::to_string(s.alert_seconds) + " exceeds " +
              std::to_string(advisory::AdvisoryState::kMaxAlertSeconds));
  require(s.alert_seconds == 0 || s.previous_action != advisory::kClearOfConflict,
          "alert seconds " + std::to_string(s.alert_seconds) +
              " need a previous advisory other than COC (COC means no alert is running)");
}

advisory::AdvisoryState advisory_state_for(const PolicyPlotState& state) {
  advisory::AdvisoryState adv;
  const unsigned updates =
      state.previous_action == advisory::kClearOfConflict ? 0U : std::max(1U, state.alert_seconds);
  for (unsigned i = 0; i < updates; ++i) {
    adv.update(state.previous_action);
  }
  return adv;
}

double PolicyGrid::ahead_ft(std::size_t row) const {
  return range_ft - (static_cast<double>(row) + 0.5) * 2.0 * range_ft / static_cast<double>(cells);
}

double PolicyGrid::right_ft(std::size_t col) const {
  return -range_ft + (static_cast<double>(col) + 0.5) * 2.0 * range_ft / static_cast<double>(cells);
}

bool cell_observation(const PolicyPlotState& s, const advisory::AdvisoryState& adv, double ahead_ft,
                      double right_ft, std::span<float> out) {
  // The ownship flies due north, so ahead is north and right is east.
  obs::OwnshipState own;
  own.vel_north = static_cast<float>(s.own_speed_ft_s);
  own.vel_east = 0.0F;
  own.vel_up = static_cast<float>(s.own_vz_ft_s);
  const double heading = s.relative_heading_deg * std::numbers::pi / 180.0;
  obs::IntruderTrack intruder;
  intruder.rel_north = static_cast<float>(ahead_ft);
  intruder.rel_east = static_cast<float>(right_ft);
  intruder.rel_up = static_cast<float>(s.relative_altitude_ft);
  intruder.vel_north = static_cast<float>(s.intruder_speed_ft_s * std::cos(heading));
  intruder.vel_east = static_cast<float>(s.intruder_speed_ft_s * std::sin(heading));
  intruder.vel_up = static_cast<float>(s.intruder_vz_ft_s);
  return obs::build_observation(obs::to_bus(own), obs::to_bus(intruder), adv, out) ==
         obs::ObsStatus::kOk;
}

PolicyGrid compute_policy_grid(const PolicyFactory& policy, const PolicyPlotState& state) {
  validate(state);
  const advisory::AdvisoryState adv = advisory_state_for(state);
  PolicyGrid grid;
  grid.cells = state.cells;
  grid.range_ft = state.range_ft;
  grid.actions.assign(state.cells * state.cells, kNoAction);

  const std::unique_ptr<Policy> p = policy();
  const std::size_t batch = std::max<std::size_t>(1, p->max_batch());
  constexpr std::size_t kF = obs::kFeatureCount;
  std::vector<float> observations(batch * kF);
  std::vector<std::uint8_t> actions(batch);
  std::vector<std::size_t> index(batch);  // grid cell of each batch row
  std::size_t rows = 0;
  const auto flush = [&] {
    if (rows == 0) {
      return;
    }
    p->decide(std::span<const float>(observations.data(), rows * kF), rows,
              std::span<std::uint8_t>(actions.data(), rows), {});
    for (std::size_t i = 0; i < rows; ++i) {
      grid.actions[index[i]] = actions[i];
    }
    rows = 0;
  };
  for (std::size_t r = 0; r < grid.cells; ++r) {
    for (std::size_t c = 0; c < grid.cells; ++c) {
      const std::span<float> out(observations.data() + rows * kF, kF);
      if (!cell_observation(state, adv, grid.ahead_ft(r), grid.right_ft(c), out)) {
        continue;
      }
      index[rows++] = r * grid.cells + c;
      if (rows == batch) {
        flush();
      }
    }
  }
  flush();
  return grid;
}

Rgb action_colour(std::uint8_t action) {
  return action < advisory::kActionCount ? rgb_hex(kPalette[action]) : kNoActionColour;
}

PolicyPlotResult render_policy_plot(const PolicyFactory& policy, const PolicyPlotState& state,
                                    const std::string& title, const std::filesystem::path& path,
                                    int width, int height) {
  // Before the (possibly long) grid, so that a bad file name fails at once.
  Canvas canvas(path, width, height);
  PolicyPlotResult result;
  result.grid = compute_policy_grid(policy, state);

  constexpr double kLeft = 88.0, kTop = 74.0, kBottom = 62.0, kLegend = 210.0;
  const double side = std::floor(std::max(
      16.0, std::min(static_cast<double>(width) - kLeft - kLegend, height - kTop - kBottom)));
  const double top = kTop + std::max(0.0, std::floor((height - kTop - kBottom - side) / 2.0));
  result.plot_area = {kLeft, top, side, side};

  canvas.text(kLeft, 14.0, title, {.size = 16.0, .colour = kInk, .bold = true});
  canvas.text(kLeft, 40.0, state_line(state, advisory_state_for(state)),
              {.size = 12.0, .colour = kGrey});
  draw_cells(canvas, result.grid, result.plot_area);
  draw_ownship(canvas, result.plot_area);
  draw_axes(canvas, result.grid, result.plot_area);
  draw_legend(canvas, result.grid, state, kLeft + side + 24.0, top);
  canvas.save();
  return result;
}

}  // namespace acas::offline::plot
