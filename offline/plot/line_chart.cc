#include "offline/plot/line_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace acas::offline::plot {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr Rgb kGridLine = rgb_hex(0xE4E4E4);

// Okabe & Ito's colour-blind-safe set, in the order series take them.
constexpr Rgb kBlue = rgb_hex(0x0072B2);
constexpr Rgb kGreen = rgb_hex(0x009E73);
constexpr Rgb kVermillion = rgb_hex(0xD55E00);

constexpr double kLeft = 84.0, kRight = 170.0, kTop = 86.0, kBottom = 58.0, kGap = 46.0;

// Environment steps as people read them: 0, 50k, 1.5M.
std::string step_label(double v) {
  char buf[32];
  const double a = std::fabs(v);
  if (a >= 1e6) {
    std::snprintf(buf, sizeof buf, "%gM", v / 1e6);
  } else if (a >= 1e3) {
    std::snprintf(buf, sizeof buf, "%gk", v / 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

struct YAxis {
  bool log = false;
  double lo = 0.0, hi = 1.0;  // log: exponents of ten
  double map(double v, const Rect& a) const {
    double t = 0.0;
    if (log) {
      t = v > 0.0 ? (std::log10(v) - lo) / (hi - lo) : kNaN;
    } else {
      t = (v - lo) / (hi - lo);
    }
    return a.y + a.h * (1.0 - t);
  }
};

YAxis fit_y(const ChartPanel& panel) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  const auto take = [&](double v) {
    if (std::isfinite(v) && (!panel.log_y || v > 0.0)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  };
  for (const Series& s : panel.series) {
    std::for_each(s.y.begin(), s.y.end(), take);
    std::for_each(s.lo.begin(), s.lo.end(), take);
    std::for_each(s.hi.begin(), s.hi.end(), take);
  }
  YAxis axis;
  axis.log = panel.log_y;
  if (!std::isfinite(lo)) {  // no data: an empty frame with a sensible scale
    lo = panel.log_y ? 0.1 : 0.0;
    hi = 1.0;
  }
  if (panel.y_min) {
    lo = *panel.y_min;
  }
  if (panel.y_max) {
    hi = *panel.y_max;
  }
  if (axis.log) {
    axis.lo = std::floor(std::log10(lo));
    axis.hi = std::ceil(std::log10(hi));
    if (axis.hi <= axis.lo) {
      axis.hi = axis.lo + 1.0;
    }
    return axis;
  }
  if (!(hi > lo)) {
    const double pad = std::max(1.0, std::fabs(lo)) * 0.5;
    lo -= pad;
    hi += pad;
  } else if (!panel.y_min || !panel.y_max) {
    const double pad = 0.05 * (hi - lo);
    lo = panel.y_min ? lo : lo - pad;
    hi = panel.y_max ? hi : hi + pad;
  }
  axis.lo = lo;
  axis.hi = hi;
  return axis;
}

void draw_panel(Canvas& canvas, const Rect& area, const ChartPanel& panel, double x_lo, double x_hi,
                const std::vector<double>& x_ticks, bool x_labels, const std::string& x_label) {
  const YAxis y = fit_y(panel);
  const auto px = [&](double v) { return area.x + (v - x_lo) / (x_hi - x_lo) * area.w; };
  const TextStyle tick_y{.size = 11.0, .colour = kInk, .h = HAlign::kRight, .v = VAlign::kMiddle};

  // Horizontal grid lines and labels.
  std::vector<double> ticks;
  double step = 1.0;
  if (y.log) {
    ticks = log_ticks(std::pow(10.0, y.lo), std::pow(10.0, y.hi));
  } else {
    ticks = nice_ticks(y.lo, y.hi, 5, &step);
  }
  for (const double t : ticks) {
    const double py = y.map(t, area);
    canvas.line(area.x, py, area.x + area.w, py, kGridLine, 1.0);
    canvas.line(area.x - 5.0, py, area.x, py, kInk, 1.0);
    canvas.text(area.x - 8.0, py, y.log ? tick_label(t, t) : tick_label(t, step), tick_y);
  }
  for (const double t : x_ticks) {
    const double x = px(t);
    canvas.line(x, area.y, x, area.y + area.h, kGridLine, 1.0);
    canvas.line(x, area.y + area.h, x, area.y + area.h + 5.0, kInk, 1.0);
    if (x_labels) {
      canvas.text(x, area.y + area.h + 8.0, step_label(t),
                  {.size = 11.0, .colour = kInk, .h = HAlign::kCenter, .v = VAlign::kTop});
    }
  }

  cairo_t* cr = canvas.context();
  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.w, area.h);
  cairo_clip(cr);
  for (const Series& s : panel.series) {
    std::vector<double> xs(s.x.size()), ys(s.x.size());
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      xs[i] = px(s.x[i]);
      ys[i] = std::isfinite(s.y[i]) ? y.map(s.y[i], area) : kNaN;
    }
    if (s.dashed) {
      const double dashes[] = {6.0, 4.0};
      cairo_set_dash(cr, dashes, 2, 0.0);
    }
    canvas.polyline(xs, ys, s.colour, 1.8);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      if (i < s.lo.size() && i < s.hi.size() && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i])) {
        const double y0 = y.map(s.lo[i], area);
        const double y1 = y.map(s.hi[i], area);
        canvas.line(xs[i], y0, xs[i], y1, s.colour, 1.2);
        canvas.line(xs[i] - 4.0, y0, xs[i] + 4.0, y0, s.colour, 1.2);
        canvas.line(xs[i] - 4.0, y1, xs[i] + 4.0, y1, s.colour, 1.2);
      }
      if (s.markers && std::isfinite(ys[i])) {
        canvas.circle(xs[i], ys[i], 3.2, s.colour);
      }
    }
  }
  cairo_restore(cr);
  canvas.stroke_rect(area, kInk, 1.0);

  canvas.text(area.x, area.y - 6.0, panel.title,
              {.size = 13.0, .colour = kInk, .bold = true, .v = VAlign::kBottom});
  y_axis_title(canvas, area, panel.y_label, 12.0);
  if (x_labels) {
    x_axis_title(canvas, area, x_label, 12.0, 28.0);
  }

  // Legend beside the panel, so it never hides data.
  double ly = area.y + 10.0;
  const double lx = area.x + area.w + 16.0;
  for (const Series& s : panel.series) {
    if (s.dashed) {
      canvas.line(lx, ly, lx + 24.0, ly, s.colour, 1.8, true);
    } else {
      canvas.line(lx, ly, lx + 24.0, ly, s.colour, 1.8);
    }
    if (s.markers) {
      canvas.circle(lx + 12.0, ly, 3.2, s.colour);
    }
    canvas.text(lx + 32.0, ly, s.label, {.size = 12.0, .colour = kInk, .v = VAlign::kMiddle});
    ly += 20.0;
  }
}

[[noreturn]] void bad_line(const std::filesystem::path& path, std::size_t line,
                           const std::string& what) {
  throw std::runtime_error(path.string() + ":" + std::to_string(line) + ": " + what);
}

// A number, or NaN for null (the log writes a non-finite value as null).
double number_field(const nlohmann::json& j, const char* key, const std::filesystem::path& path,
                    std::size_t line) {
  const auto it = j.find(key);
  if (it == j.end()) {
    bad_line(path, line, std::string("missing field \"") + key + "\"");
  }
  if (it->is_null()) {
    return kNaN;
  }
  if (!it->is_number()) {
    bad_line(path, line, std::string("field \"") + key + "\" is not a number");
  }
  return it->get<double>();
}

Estimate estimate_field(const nlohmann::json& j, const char* key, const std::filesystem::path& path,
                        std::size_t line) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_object()) {
    bad_line(path, line, std::string("missing object \"") + key + "\"");
  }
  Estimate e;
  e.value = number_field(*it, "value", path, line);
  const auto ci = it->find("ci95");
  if (ci == it->end() || !ci->is_array() || ci->size() != 2 || !(*ci)[0].is_number() ||
      !(*ci)[1].is_number()) {
    bad_line(path, line, std::string("\"") + key + ".ci95\" is not [lo, hi]");
  }
  e.lo = (*ci)[0].get<double>();
  e.hi = (*ci)[1].get<double>();
  return e;
}

}  // namespace

std::vector<Rect> render_chart(const Chart& chart, const std::filesystem::path& path, int width,
                               int height) {
  if (chart.panels.empty()) {
    throw std::invalid_argument(path.string() + ": a chart needs at least one panel");
  }
  Canvas canvas(path, width, height);
  double x_lo = std::numeric_limits<double>::infinity();
  double x_hi = -x_lo;
  for (const ChartPanel& p : chart.panels) {
    for (const Series& s : p.series) {
      for (const double x : s.x) {
        if (std::isfinite(x)) {
          x_lo = std::min(x_lo, x);
          x_hi = std::max(x_hi, x);
        }
      }
    }
  }
  if (!std::isfinite(x_lo)) {
    x_lo = 0.0;
    x_hi = 1.0;
  }
  x_lo = std::min(x_lo, 0.0);  // steps count from 0: the start of the run is part of the story
  if (!(x_hi > x_lo)) {
    x_hi = x_lo + 1.0;
  }
  const std::vector<double> x_ticks = nice_ticks(x_lo, x_hi, 8);
  // A little room on the right, so that the last evaluation's marker and bar are not clipped.
  x_hi += 0.02 * (x_hi - x_lo);

  canvas.text(kLeft, 12.0, chart.title, {.size = 16.0, .colour = kInk, .bold = true});
  canvas.text(kLeft, 36.0, chart.subtitle, {.size = 12.0, .colour = kGrey});

  const auto n = static_cast<double>(chart.panels.size());
  const double w = std::max(16.0, width - kLeft - kRight);
  const double h = std::max(16.0, (height - kTop - kBottom - kGap * (n - 1.0)) / n);
  std::vector<Rect> areas;
  for (std::size_t i = 0; i < chart.panels.size(); ++i) {
    const Rect area{kLeft, kTop + static_cast<double>(i) * (h + kGap), w, h};
    draw_panel(canvas, area, chart.panels[i], x_lo, x_hi, x_ticks, i + 1 == chart.panels.size(),
               chart.x_label);
    areas.push_back(area);
  }
  canvas.save();
  return areas;
}

TrainingLog read_training_log(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path.string() + ": cannot open the training log");
  }
  TrainingLog log;
  std::string text;
  std::size_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) {
      continue;
    }
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      bad_line(path, line, std::string("not a JSON object: ") + e.what());
    }
    if (!j.is_object()) {
      bad_line(path, line, "not a JSON object");
    }
    const auto type = j.find("type");
    if (type == j.end() || !type->is_string()) {
      bad_line(path, line, "missing string field \"type\"");
    }
    if (*type == "train") {
      TrainLine t;
      t.step = number_field(j, "step", path, line);
      t.loss = number_field(j, "loss", path, line);
      t.epsilon = number_field(j, "epsilon", path, line);
      t.recent_nmac = number_field(j, "recent_nmac", path, line);
      t.recent_alert = number_field(j, "recent_alert", path, line);
      t.recent_reversal = number_field(j, "recent_reversal", path, line);
      t.steps_per_s = number_field(j, "steps_per_s", path, line);
      log.train.push_back(t);
    } else if (*type == "eval") {
      EvalLine e;
      e.step = number_field(j, "step", path, line);
      e.p[kEvalNmac] = estimate_field(j, "p_nmac", path, line);
      e.p[kEvalAlert] = estimate_field(j, "p_alert", path, line);
      e.p[kEvalReversal] = estimate_field(j, "p_reversal", path, line);
      log.eval.push_back(e);
    }
  }
  if (in.bad()) {
    throw std::runtime_error(path.string() + ": read error after line " + std::to_string(line));
  }
  return log;
}

Chart training_chart(const TrainingLog& log, const std::string& title) {
  Chart chart;
  chart.title = title;
  chart.x_label = "environment steps";
  std::ostringstream sub;
  sub << log.train.size() << " training log lines, " << log.eval.size() << " evaluations";
  if (!log.train.empty()) {
    const TrainLine& last = log.train.back();
    sub << "  |  last step " << step_label(last.step);
    if (std::isfinite(last.steps_per_s)) {
      sub << " at " << static_cast<long long>(std::llround(last.steps_per_s)) << " steps/s";
    }
    if (std::isfinite(last.loss)) {
      sub << ", loss " << std::setprecision(3) << last.loss;
    }
  }
  chart.subtitle = sub.str();

  ChartPanel loss{.title = "TD loss (mean over each log interval)", .y_label = "loss"};
  Series loss_series{.label = "loss", .colour = kBlue};
  std::size_t positive = 0;
  for (const TrainLine& t : log.train) {
    loss_series.x.push_back(t.step);
    loss_series.y.push_back(t.loss);
    positive += t.loss > 0.0 ? 1 : 0;
  }
  // Loss falls over orders of magnitude; a log axis shows the whole run, where it can.
  loss.log_y = positive >= 2;
  loss.series.push_back(std::move(loss_series));
  chart.panels.push_back(std::move(loss));

  ChartPanel rates{.title = "Training episodes (exploring policy, recent)",
                   .y_label = "share of episodes",
                   .y_min = 0.0,
                   .y_max = 1.0};
  Series nmac{.label = "NMAC", .colour = kVermillion};
  Series alert{.label = "alert", .colour = kBlue};
  Series reversal{.label = "reversal", .colour = kGreen};
  Series epsilon{.label = "epsilon", .colour = kGrey, .dashed = true};
  for (const TrainLine& t : log.train) {
    for (Series* s : {&nmac, &alert, &reversal, &epsilon}) {
      s->x.push_back(t.step);
    }
    nmac.y.push_back(t.recent_nmac);
    alert.y.push_back(t.recent_alert);
    reversal.y.push_back(t.recent_reversal);
    epsilon.y.push_back(t.epsilon);
  }
  rates.series = {std::move(nmac), std::move(alert), std::move(reversal), std::move(epsilon)};
  chart.panels.push_back(std::move(rates));

  if (!log.eval.empty()) {
    ChartPanel eval{.title = "Held-out evaluation (greedy policy), 95% intervals",
                    .y_label = "probability",
                    .y_min = 0.0};
    const std::array<const char*, 3> names = {"P(NMAC)", "P(Alert)", "P(Reversal)"};
    const std::array<Rgb, 3> colours = {kVermillion, kBlue, kGreen};
    for (std::size_t m = 0; m < 3; ++m) {
      Series s{.label = names[m], .colour = colours[m], .markers = true};
      for (const EvalLine& e : log.eval) {
        s.x.push_back(e.step);
        s.y.push_back(e.p[m].value);
        s.lo.push_back(e.p[m].lo);
        s.hi.push_back(e.p[m].hi);
      }
      eval.series.push_back(std::move(s));
    }
    chart.panels.push_back(std::move(eval));
  }
  return chart;
}

}  // namespace acas::offline::plot
