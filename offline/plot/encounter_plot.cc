#include "offline/plot/encounter_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace acas::offline::plot {

namespace {

constexpr Rgb kFrame = rgb_hex(0xCCCCCC);
constexpr Rgb kNmac = rgb_hex(0xB22222);
constexpr double kFtPerNm = 6076.12;

// Cell geometry, px: a title line, the square top-down view, the altitude strip.
constexpr double kCellW = 280.0, kMargin = 14.0, kTitleH = 20.0, kAltH = 90.0, kViewAltGap = 10.0,
                 kCellFoot = 16.0;
constexpr double kView = kCellW - 2.0 * kMargin;
constexpr double kCellH = kTitleH + kView + kViewAltGap + kAltH + kCellFoot;
constexpr double kHeaderH = 58.0;

struct Tracks {
  std::vector<AircraftState> own, intruder;
  std::size_t cpa = 0;  // second of the closest horizontal approach
};

Tracks fly_both(const Encounter& e, const DynamicsConfig& dynamics) {
  Tracks t{flown_track(e.ownship, e.ownship_commands, e.duration_s, dynamics),
           flown_track(e.intruder, e.intruder_commands, e.duration_s, dynamics), 0};
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < t.own.size(); ++s) {
    const double r = std::hypot(t.intruder[s].north_ft - t.own[s].north_ft,
                                t.intruder[s].east_ft - t.own[s].east_ft);
    if (r < best) {
      best = r;
      t.cpa = s;
    }
  }
  return t;
}

void draw_top_down(Canvas& c, const Rect& area, const Tracks& t) {
  double n_lo = std::numeric_limits<double>::infinity(), n_hi = -n_lo, e_lo = n_lo, e_hi = -n_lo;
  for (const auto* track : {&t.own, &t.intruder}) {
    for (const AircraftState& s : *track) {
      n_lo = std::min(n_lo, s.north_ft);
      n_hi = std::max(n_hi, s.north_ft);
      e_lo = std::min(e_lo, s.east_ft);
      e_hi = std::max(e_hi, s.east_ft);
    }
  }
  // Equal scales on both axes, north up, with a margin; never tighter than 2000 ft across.
  const double side = std::max({n_hi - n_lo, e_hi - e_lo, 2000.0}) * 1.1;
  const double n_mid = 0.5 * (n_lo + n_hi);
  const double e_mid = 0.5 * (e_lo + e_hi);
  const auto px = [&](double e) { return area.x + area.w * (0.5 + (e - e_mid) / side); };
  const auto py = [&](double n) { return area.y + area.h * (0.5 - (n - n_mid) / side); };
  c.stroke_rect(area, kFrame, 1.0);
  for (const auto& [track, colour] :
       {std::pair{&t.own, kOwnshipColour}, std::pair{&t.intruder, kIntruderColour}}) {
    std::vector<double> xs, ys;
    for (const AircraftState& s : *track) {
      xs.push_back(px(s.east_ft));
      ys.push_back(py(s.north_ft));
    }
    c.polyline(xs, ys, colour, 1.6);
    c.circle(xs.front(), ys.front(), 3.2, colour);  // start
  }
  const AircraftState& o = t.own[t.cpa];
  const AircraftState& i = t.intruder[t.cpa];
  c.line(px(o.east_ft), py(o.north_ft), px(i.east_ft), py(i.north_ft), kInk, 1.0, true);
  c.circle(px(o.east_ft), py(o.north_ft), 2.2, kInk);
  c.circle(px(i.east_ft), py(i.north_ft), 2.2, kInk);
  char label[48];
  std::snprintf(label, sizeof label, "%.2g NM across", side / kFtPerNm);
  c.text(area.x + 4.0, area.y + area.h - 4.0, label,
         {.size = 9.0, .colour = kGrey, .v = VAlign::kBottom});
}

void draw_altitude(Canvas& c, const Rect& area, const Tracks& t) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto* track : {&t.own, &t.intruder}) {
    for (const AircraftState& s : *track) {
      lo = std::min(lo, s.up_ft);
      hi = std::max(hi, s.up_ft);
    }
  }
  const double pad = std::max(100.0, 0.08 * (hi - lo));
  lo -= pad;
  hi += pad;
  const double t_end = static_cast<double>(t.own.size() - 1);
  const auto px = [&](double s) { return area.x + area.w * s / t_end; };
  const auto py = [&](double up) { return area.y + area.h * (hi - up) / (hi - lo); };
  c.stroke_rect(area, kFrame, 1.0);
  const double x_cpa = px(static_cast<double>(t.cpa));
  c.line(x_cpa, area.y, x_cpa, area.y + area.h, kGrey, 0.8, true);
  for (const auto& [track, colour] :
       {std::pair{&t.own, kOwnshipColour}, std::pair{&t.intruder, kIntruderColour}}) {
    std::vector<double> xs, ys;
    for (std::size_t s = 0; s < track->size(); ++s) {
      xs.push_back(px(static_cast<double>(s)));
      ys.push_back(py((*track)[s].up_ft));
    }
    c.polyline(xs, ys, colour, 1.4);
  }
  const TextStyle small{.size = 9.0, .colour = kGrey};
  char label[48];
  std::snprintf(label, sizeof label, "%.0f ft", hi);
  c.text(area.x + 3.0, area.y + 2.0, label, small);
  std::snprintf(label, sizeof label, "%.0f ft", lo);
  c.text(area.x + 3.0, area.y + area.h - 2.0, label,
         {.size = 9.0, .colour = kGrey, .v = VAlign::kBottom});
  std::snprintf(label, sizeof label, "%.0f s", t_end);
  c.text(area.x + area.w, area.y + area.h + 2.0, label,
         {.size = 9.0, .colour = kGrey, .h = HAlign::kRight});
}

}  // namespace

std::vector<AircraftState> flown_track(const AircraftState& start,
                                       const std::vector<CommandSegment>& commands,
                                       std::uint32_t duration_s, const DynamicsConfig& dynamics) {
  std::vector<AircraftState> track{start};
  AircraftState s = start;
  const double dt = 1.0 / dynamics.substeps;
  for (std::uint32_t t = 0; t < duration_s; ++t) {
    const Command command = command_at(commands, t);
    for (std::uint32_t k = 0; k < dynamics.substeps; ++k) {
      integrate(s, command, dt, dynamics);
    }
    track.push_back(s);
  }
  return track;
}

EncounterPlotResult render_encounter_plot(const std::vector<Encounter>& encounters,
                                          const DynamicsConfig& dynamics, std::size_t count,
                                          const std::string& title,
                                          const std::filesystem::path& path) {
  const std::size_t n = std::min(count, encounters.size());
  if (n == 0) {
    throw std::invalid_argument("no encounters to plot");
  }
  if (dynamics.substeps == 0) {
    throw std::invalid_argument("substeps must be at least 1");
  }
  const auto cols = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const std::size_t rows = (n + cols - 1) / cols;
  EncounterPlotResult result;
  result.drawn = n;
  result.width = static_cast<int>(kCellW * static_cast<double>(cols));
  result.height = static_cast<int>(kHeaderH + kCellH * static_cast<double>(rows));
  Canvas c(path, result.width, result.height);

  c.text(kMargin, 10.0, title, {.size = 15.0, .colour = kInk, .bold = true});
  const TextStyle legend{.size = 11.0, .colour = kInk};
  double x = kMargin;
  c.line(x, 42.0, x + 18.0, 42.0, kOwnshipColour, 2.0);
  c.text(x + 24.0, 36.0, "ownship", legend);
  x += 24.0 + c.text_width("ownship", 11.0) + 18.0;
  c.line(x, 42.0, x + 18.0, 42.0, kIntruderColour, 2.0);
  c.text(x + 24.0, 36.0, "intruder", legend);
  x += 24.0 + c.text_width("intruder", 11.0) + 18.0;
  c.text(x, 36.0,
         "flown unequipped; top-down north up (dot: start, dashed: closest approach), "
         "altitude against time below",
         {.size = 11.0, .colour = kGrey});

  for (std::size_t k = 0; k < n; ++k) {
    const Encounter& e = encounters[k];
    const double x0 = kCellW * static_cast<double>(k % cols);
    const double y0 = kHeaderH + kCellH * static_cast<double>(k / cols);
    const Tracks t = fly_both(e, dynamics);
    char label[96];
    std::snprintf(label, sizeof label, "#%llu  weight %.3g", static_cast<unsigned long long>(e.id),
                  e.weight);
    c.text(x0 + kMargin, y0 + 4.0, label, {.size = 11.0, .colour = kInk});
    if (e.nominal_nmac) {
      c.text(x0 + kCellW - kMargin, y0 + 4.0, "NMAC",
             {.size = 11.0, .colour = kNmac, .bold = true, .h = HAlign::kRight});
    }
    const Rect top{x0 + kMargin, y0 + kTitleH, kView, kView};
    if (k == 0) {
      result.first_cell_top_down = top;
    }
    draw_top_down(c, top, t);
    draw_altitude(c, {x0 + kMargin, y0 + kTitleH + kView + kViewAltGap, kView, kAltH}, t);
  }
  c.save();
  return result;
}

}  // namespace acas::offline::plot
