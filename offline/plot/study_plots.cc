#include "offline/plot/study_plots.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "offline/plot/canvas.h"
#include "offline/plot/line_chart.h"

namespace acas::offline::plot {

namespace {

constexpr Rgb kTrialBlue = rgb_hex(0x0072B2);
constexpr Rgb kBestVermillion = rgb_hex(0xD55E00);
constexpr Rgb kTargetGreen = rgb_hex(0x009E73);
constexpr Rgb kBandGrey = rgb_hex(0x888888);
constexpr Rgb kScatterGrid = rgb_hex(0xE4E4E4);

// V grows with the square of each metric's ratio to its target, so early trials can be orders of
// magnitude worse than late ones; a log axis shows both, where every value is positive.
bool spans_decades(const std::vector<double>& values) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const double v : values) {
    if (std::isfinite(v)) {
      if (v <= 0.0) {
        return false;
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return std::isfinite(lo) && hi > 20.0 * lo;
}

std::filesystem::path objective_plot(const tune::StudyReport& report,
                                     const std::filesystem::path& dir) {
  const tune::ObjectiveTrace trace = tune::objective_trace(report);
  ChartPanel panel{.title = "Score V of each trial (its counted seed); lower is better",
                   .y_label = "V"};
  panel.log_y = spans_decades(trace.value);
  panel.series.push_back({.label = "trial",
                          .colour = kTrialBlue,
                          .x = trace.iteration,
                          .y = trace.value,
                          .markers = true});
  panel.series.push_back({.label = "best so far",
                          .colour = kBestVermillion,
                          .x = trace.iteration,
                          .y = trace.best_so_far,
                          .dashed = true});
  const Chart chart{.title = "Objective by iteration",
                    .subtitle = report.study,
                    .x_label = "iteration (trial id)",
                    .panels = {panel}};
  const std::filesystem::path path = dir / "objective.png";
  render_chart(chart, path, 900, 520);
  return path;
}

std::filesystem::path slice_plot(const tune::StudyReport& report, const tune::SurrogateSlice& s,
                                 const std::filesystem::path& dir) {
  std::vector<double> upper, lower;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    upper.push_back(s.mean[i] + 2.0 * s.sd[i]);
    lower.push_back(s.mean[i] - 2.0 * s.sd[i]);
  }
  ChartPanel panel{.title = "Surrogate along " + s.parameter + ", the others at trial " +
                            std::to_string(s.best_trial) + "'s values",
                   .y_label = "V"};
  panel.series.push_back({.label = "mean", .colour = kTrialBlue, .x = s.x, .y = s.mean});
  panel.series.push_back(
      {.label = "mean + 2 sd", .colour = kBandGrey, .x = s.x, .y = upper, .dashed = true});
  panel.series.push_back(
      {.label = "mean - 2 sd", .colour = kBandGrey, .x = s.x, .y = lower, .dashed = true});
  panel.series.push_back({.label = "trial " + std::to_string(s.best_trial),
                          .colour = kBestVermillion,
                          .x = {s.best_x},
                          .y = {s.best_value},
                          .markers = true});
  const Chart chart{.title = "Gaussian-process surrogate: " + s.parameter,
                    .subtitle = report.study + " (refitted on the done trials)",
                    .x_label = s.parameter + " cost",
                    .panels = {panel}};
  const std::filesystem::path path = dir / ("surrogate-" + s.parameter + ".png");
  render_chart(chart, path, 900, 520);
  return path;
}

// A linear axis from 0 to a little above the largest value (or the target).
struct ScatterAxis {
  double hi = 1.0;
  std::vector<double> ticks;
  double step = 1.0;
  explicit ScatterAxis(double max_value) {
    hi = max_value > 0.0 ? 1.1 * max_value : 1.0;
    ticks = nice_ticks(0.0, hi, 6, &step);
    hi = std::max(hi, ticks.empty() ? hi : ticks.back());
  }
};

std::filesystem::path metrics_plot(const tune::StudyReport& report,
                                   const std::filesystem::path& dir) {
  const std::array<double, 3>& targets = report.config.score.targets;
  double max_nmac = targets[offline::kNmac], max_alert = targets[offline::kAlert];
  for (const tune::ReportTrial& r : report.trials) {
    if (r.counted) {
      max_nmac = std::max(max_nmac, r.counted->p[offline::kNmac].value);
      max_alert = std::max(max_alert, r.counted->p[offline::kAlert].value);
    }
  }
  const ScatterAxis ax(max_nmac), ay(max_alert);
  const std::filesystem::path path = dir / "metrics.png";
  Canvas canvas(path, 900, 760);
  const Rect area{84.0, 86.0, 900.0 - 84.0 - 40.0, 760.0 - 86.0 - 70.0};
  const auto px = [&](double v) { return area.x + v / ax.hi * area.w; };
  const auto py = [&](double v) { return area.y + area.h * (1.0 - v / ay.hi); };

  canvas.text(area.x, 12.0, "P(Alert) against P(NMAC)",
              {.size = 16.0, .colour = kInk, .bold = true});
  canvas.text(area.x, 36.0,
              report.study +
                  ": each done trial's counted seed, labelled by trial id; the best "
                  "in vermillion, the score's targets dashed",
              {.size = 12.0, .colour = kGrey});
  for (const double t : ax.ticks) {
    canvas.line(px(t), area.y, px(t), area.y + area.h, kScatterGrid, 1.0);
    canvas.text(px(t), area.y + area.h + 8.0, tick_label(t, ax.step),
                {.size = 11.0, .colour = kInk, .h = HAlign::kCenter});
  }
  for (const double t : ay.ticks) {
    canvas.line(area.x, py(t), area.x + area.w, py(t), kScatterGrid, 1.0);
    canvas.text(area.x - 8.0, py(t), tick_label(t, ay.step),
                {.size = 11.0, .colour = kInk, .h = HAlign::kRight, .v = VAlign::kMiddle});
  }
  canvas.line(px(targets[offline::kNmac]), area.y, px(targets[offline::kNmac]), area.y + area.h,
              kTargetGreen, 1.5, true);
  canvas.line(area.x, py(targets[offline::kAlert]), area.x + area.w, py(targets[offline::kAlert]),
              kTargetGreen, 1.5, true);
  canvas.text(px(targets[offline::kNmac]) + 4.0, area.y + 4.0, "target P(NMAC)",
              {.size = 11.0, .colour = kTargetGreen});
  canvas.text(area.x + area.w - 4.0, py(targets[offline::kAlert]) - 4.0, "target P(Alert)",
              {.size = 11.0, .colour = kTargetGreen, .h = HAlign::kRight, .v = VAlign::kBottom});

  const std::vector<const tune::ReportTrial*> best = tune::best_trials(report, 1);
  for (const tune::ReportTrial& r : report.trials) {
    if (!r.counted) {
      continue;
    }
    const bool is_best = !best.empty() && best.front() == &r;
    const double x = px(r.counted->p[offline::kNmac].value);
    const double y = py(r.counted->p[offline::kAlert].value);
    const Rgb colour = is_best ? kBestVermillion : kTrialBlue;
    canvas.circle(x, y, is_best ? 6.0 : 4.0, colour);
    canvas.text(x + 7.0, y, std::to_string(r.trial.id),
                {.size = 11.0, .colour = colour, .bold = is_best, .v = VAlign::kMiddle});
  }
  canvas.stroke_rect(area, kInk, 1.0);
  x_axis_title(canvas, area, "P(NMAC)", 12.0);
  y_axis_title(canvas, area, "P(Alert)", 12.0);
  canvas.save();
  return path;
}

}  // namespace

std::vector<std::filesystem::path> write_study_plots(const tune::StudyReport& report,
                                                     const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written = {objective_plot(report, dir)};
  for (const tune::SurrogateSlice& s : tune::surrogate_slices(report, 101)) {
    written.push_back(slice_plot(report, s, dir));
  }
  written.push_back(metrics_plot(report, dir));
  return written;
}

}  // namespace acas::offline::plot
