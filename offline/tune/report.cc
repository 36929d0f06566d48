#include "offline/tune/report.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

#include "offline/optimize/gaussian_process.h"
#include "offline/tune/study.h"

namespace acas::offline::tune {

namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

// Columns as wide as their widest cell, two spaces apart, left aligned.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) { rows_.push_back(std::move(header)); }
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  void print(const std::string& title, std::ostream& out) const {
    std::vector<std::size_t> widths;
    for (const auto& row : rows_) {
      widths.resize(std::max(widths.size(), row.size()), 0);
      for (std::size_t c = 0; c < row.size(); ++c) {
        widths[c] = std::max(widths[c], row[c].size());
      }
    }
    out << title << "\n";
    for (const auto& row : rows_) {
      for (std::size_t c = 0; c + 1 < row.size(); ++c) {
        out << std::left << std::setw(static_cast<int>(widths[c] + 2)) << row[c];
      }
      if (!row.empty()) {
        out << row.back();
      }
      out << "\n";
    }
    out << "\n";
  }

 private:
  std::vector<std::vector<std::string>> rows_;
};

std::string number(double v, int digits) {
  std::ostringstream out;
  out << std::setprecision(digits) << v;
  return out.str();
}

std::string interval_cell(const Interval& i) {
  return number(i.value, 4) + " [" + number(i.lo, 3) + ", " + number(i.hi, 3) + "]";
}

// Costs as the paper tabulates them: four decimals, a proposal's -2e-16 at a bound shown as 0.
std::string cost(double v) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << std::round(v * 1e4) / 1e4 + 0.0;
  return out.str();
}

std::optional<Metrics> counted_metrics(const TrialRecord& t, const std::vector<RunRecord>& runs) {
  for (const RunRecord& r : runs) {
    if (r.seed_index == t.best_seed && r.status == RunStatus::kDone) {
      return metrics_from_json(r.metrics);
    }
  }
  return std::nullopt;
}

const ReportTrial* best_done(const StudyReport& report) {
  const std::vector<const ReportTrial*> best = best_trials(report, 1);
  return best.empty() ? nullptr : best.front();
}

}  // namespace

StudyReport load_study_report(const StudyStore& store) {
  StudyReport report;
  report.study = store.path().string();
  report.config = load_study_config(store);
  for (TrialRecord& t : store.trials()) {
    ReportTrial r;
    r.runs = store.runs(t.id);
    if (t.status == RunStatus::kDone && t.value) {
      r.counted = counted_metrics(t, r.runs);
    }
    r.trial = std::move(t);
    report.trials.push_back(std::move(r));
  }
  return report;
}

std::vector<const ReportTrial*> best_trials(const StudyReport& report, std::size_t top) {
  std::vector<const ReportTrial*> done;
  for (const ReportTrial& r : report.trials) {
    if (r.trial.status == RunStatus::kDone && r.trial.value && r.counted) {
      done.push_back(&r);
    }
  }
  std::stable_sort(done.begin(), done.end(), [](const ReportTrial* a, const ReportTrial* b) {
    return *a->trial.value < *b->trial.value;
  });
  done.resize(std::min(done.size(), top));
  return done;
}

void print_report(const StudyReport& report, std::size_t top, std::ostream& out) {
  const StudyConfig& c = report.config;
  const std::vector<const ReportTrial*> best = best_trials(report, top);
  const auto done = std::count_if(report.trials.begin(), report.trials.end(),
                                  [](const ReportTrial& r) { return r.counted.has_value(); });
  out << "study " << report.study << ": " << report.trials.size() << " trials, " << done
      << " done; score targets " << number(c.score.targets[0], 5) << ", "
      << number(c.score.targets[1], 5) << ", " << number(c.score.targets[2], 5) << ", weights "
      << number(c.score.weights[0], 3) << ", " << number(c.score.weights[1], 3) << ", "
      << number(c.score.weights[2], 3) << "\n\n";

  TextTable metrics({"rank", "trial", "origin", "seed", "P(NMAC) [95% CI]", "P(Alert)",
                     "P(Reversal)", "risk ratio [95% CI]", "value"});
  std::vector<std::string> parameter_header = {"rank", "trial"};
  parameter_header.insert(parameter_header.end(), c.space.names.begin(), c.space.names.end());
  TextTable parameters(parameter_header);
  std::vector<std::string> alert_header = {"rank", "trial"};
  for (std::size_t k = 0; k < c.seeds_per_trial; ++k) {
    alert_header.push_back("seed " + std::to_string(k));
  }
  alert_header.insert(alert_header.end(), {"variance", "stability"});
  TextTable alerts(alert_header);

  for (std::size_t i = 0; i < best.size(); ++i) {
    const ReportTrial& r = *best[i];
    const std::string rank = std::to_string(i + 1);
    const std::string id = std::to_string(r.trial.id);
    metrics.add(
        {rank, id, to_string(r.trial.origin), std::to_string(r.trial.best_seed),
         interval_cell(r.counted->reweighted.p[kNmac]),
         number(r.counted->reweighted.p[kAlert].value, 4),
         number(r.counted->reweighted.p[kReversal].value, 4),
         r.counted->reweighted.risk_ratio ? interval_cell(*r.counted->reweighted.risk_ratio) : "-",
         number(*r.trial.value, 5)});
    std::vector<std::string> p = {rank, id};
    for (Eigen::Index d = 0; d < r.trial.parameters.size(); ++d) {
      p.push_back(cost(r.trial.parameters(d)));
    }
    parameters.add(p);
    std::vector<std::string> a = {rank, id};
    for (std::size_t k = 0; k < c.seeds_per_trial; ++k) {
      std::string cell = "-";
      for (const RunRecord& run : r.runs) {
        if (run.seed_index == static_cast<int>(k) && run.status == RunStatus::kDone) {
          cell = number(metrics_from_json(run.metrics).reweighted.p[kAlert].value, 4);
        }
      }
      a.push_back(cell);
    }
    a.push_back(number(r.trial.alert_variance, 3));
    a.push_back(r.trial.unstable ? "UNSTABLE" : "stable");
    alerts.add(a);
  }
  const std::string n = std::to_string(best.size());
  metrics.print("Top " + n +
                    " trials by value (re-weighted metrics of the seed each is counted by, "
                    "schemas/metrics.md)",
                out);
  parameters.print("Their reward parameters (NMAC fixed at -1)", out);
  alerts.print("P(Alert) of each seed, its variance and the stability flag (max variance " +
                   number(c.max_alert_variance, 3) + ")",
               out);
}

ObjectiveTrace objective_trace(const StudyReport& report) {
  ObjectiveTrace trace;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < report.trials.size(); ++i) {
    const ReportTrial& r = report.trials[i];
    const double v = r.counted ? *r.trial.value : kNoValue;
    if (std::isfinite(v)) {
      best = std::min(best, v);
    }
    trace.iteration.push_back(static_cast<double>(i + 1));
    trace.value.push_back(v);
    trace.best_so_far.push_back(std::isfinite(best) ? best : kNoValue);
  }
  return trace;
}

std::vector<SurrogateSlice> surrogate_slices(const StudyReport& report, std::size_t points) {
  const optimize::SearchSpace& space = report.config.space;
  std::vector<const ReportTrial*> done;
  for (const ReportTrial& r : report.trials) {
    if (r.counted) {
      done.push_back(&r);
    }
  }
  const ReportTrial* best = best_done(report);
  if (done.size() < 2 || best == nullptr || points < 2) {
    return {};
  }
  Eigen::MatrixXd x(static_cast<Eigen::Index>(done.size()), space.dimension());
  Eigen::VectorXd y(x.rows());
  for (std::size_t i = 0; i < done.size(); ++i) {
    x.row(static_cast<Eigen::Index>(i)) = done[i]->trial.parameters.transpose();
    y(static_cast<Eigen::Index>(i)) = *done[i]->trial.value;
  }
  const optimize::GaussianProcess gp =
      optimize::fit_gaussian_process(space, x, y, report.config.proposer.fit, report.config.seed);
  std::vector<SurrogateSlice> slices;
  for (Eigen::Index d = 0; d < space.dimension(); ++d) {
    SurrogateSlice s;
    s.parameter = space.names[static_cast<std::size_t>(d)];
    s.best_x = best->trial.parameters(d);
    s.best_value = *best->trial.value;
    s.best_trial = best->trial.id;
    Eigen::VectorXd point = best->trial.parameters;
    for (std::size_t i = 0; i < points; ++i) {
      const double t = static_cast<double>(i) / static_cast<double>(points - 1);
      point(d) = space.lower(d) + t * (space.upper(d) - space.lower(d));
      const optimize::GpPrediction p = gp.predict(point);
      s.x.push_back(point(d));
      s.mean.push_back(p.mean);
      s.sd.push_back(std::sqrt(std::max(p.variance, 0.0)));
    }
    slices.push_back(std::move(s));
  }
  return slices;
}

}  // namespace acas::offline::tune
