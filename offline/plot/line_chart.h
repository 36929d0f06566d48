// Line charts: stacked panels sharing an x axis, each with its own y axis (linear or log) and
// legend; series may carry confidence intervals, drawn as error bars. And the chart of a training
// run: loss, training-episode rates and held-out evaluations from `acas train`'s log.jsonl.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "offline/plot/canvas.h"

namespace acas::offline::plot {

struct Series {
  std::string label{};
  Rgb colour{};
  std::vector<double> x{}, y{};  // a non-finite y is a gap
  // Both empty, or one bound per point: error bars from lo to hi.
  std::vector<double> lo{}, hi{};
  bool markers = false;
  bool dashed = false;
};

struct ChartPanel {
  std::string title{};
  std::string y_label{};
  bool log_y = false;  // values <= 0 are then gaps
  // Fixed y limits; each one left empty is fitted to the data.
  std::optional<double> y_min{}, y_max{};
  std::vector<Series> series{};
};

struct Chart {
  std::string title, subtitle;
  std::string x_label;
  std::vector<ChartPanel> panels;  // stacked top to bottom, the x axis labelled on the last
};

// Draws `chart` to `path` (.png or .svg); returns the plot area of each panel, in pixels.
// Throws std::invalid_argument for a chart without panels or an unknown extension.
std::vector<Rect> render_chart(const Chart& chart, const std::filesystem::path& path,
                               int width = 900, int height = 900);

// `acas train`'s log.jsonl, the fields the chart shows (NaN where a line has null).
struct TrainLine {
  double step = 0.0, loss = 0.0, epsilon = 0.0;
  double recent_nmac = 0.0, recent_alert = 0.0, recent_reversal = 0.0;
  double steps_per_s = 0.0;
};
struct Estimate {
  double value = 0.0, lo = 0.0, hi = 0.0;  // lo, hi: the 95 % interval
};
enum EvalMetric : std::uint8_t { kEvalNmac, kEvalAlert, kEvalReversal };
struct EvalLine {
  double step = 0.0;
  std::array<Estimate, 3> p;  // indexed by EvalMetric
};
struct TrainingLog {
  std::vector<TrainLine> train;
  std::vector<EvalLine> eval;
};

// Lines of another "type" are skipped, blank lines too. A line that is not JSON, or a "train" or
// "eval" line lacking a field (or holding one of the wrong type), throws std::runtime_error
// "PATH:LINE: what is wrong".
TrainingLog read_training_log(const std::filesystem::path& path);

// Loss; training rates (with epsilon); evaluation P(NMAC), P(Alert), P(Reversal) with their
// intervals (the last panel only when the log has evaluations).
Chart training_chart(const TrainingLog& log, const std::string& title);

}  // namespace acas::offline::plot
