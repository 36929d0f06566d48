// The reward-tuning optimizer (offline/tune) on two test functions with known optima: Branin
// (2-D, minimum 0.397887) and Hartmann-3 (3-D, minimum -3.86278). For each, the median simple
// regret (best value found minus the optimum) after a budget of evaluations over repetitions, for
//   - GP-EI: a maximin Latin hypercube initial design, then expected improvement, one at a time;
//   - GP-EI async: the same, but with `pending` proposals still running whenever a new one is
//     made (pending + 1 workers, the oldest finishing first), for each pending-point strategy;
//   - random search and the Latin hypercube alone, with the whole budget.
// Every run is seeded by (seed, function, repetition), so the table does not depend on --threads.
// A plain program: what it measures is regret, not time (the time column is for scale only).
//
//   tune_bench [--repetitions=20] [--evaluations=30] [--initial=0 (auto: 2d + 2)] [--pending=3]
//              [--threads=2] [--seed=1]
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <functional>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "offline/common/counter_rng.h"
#include "offline/common/parallel.h"
#include "offline/optimize/latin_hypercube.h"
#include "offline/optimize/proposer.h"
#include "tools/bench/bench_flags.h"

namespace {

using acas::bench::take_flag;
using acas::offline::CounterRng;
namespace optimize = acas::offline::optimize;

struct TestFunction {
  const char* name;
  optimize::SearchSpace space;
  double optimum;
  std::function<double(const Eigen::VectorXd&)> f;
};

double branin(const Eigen::VectorXd& x) {
  const double pi = std::numbers::pi;
  const double b = 5.1 / (4 * pi * pi);
  const double c = 5 / pi;
  const double t = 1 / (8 * pi);
  const double u = x[1] - b * x[0] * x[0] + c * x[0] - 6;
  return u * u + 10 * (1 - t) * std::cos(x[0]) + 10;
}

double hartmann3(const Eigen::VectorXd& x) {
  static const double alpha[4] = {1.0, 1.2, 3.0, 3.2};
  static const double a[4][3] = {{3, 10, 30}, {0.1, 10, 35}, {3, 10, 30}, {0.1, 10, 35}};
  static const double p[4][3] = {{0.3689, 0.1170, 0.2673},
                                 {0.4699, 0.4387, 0.7470},
                                 {0.1091, 0.8732, 0.5547},
                                 {0.0381, 0.5743, 0.8828}};
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    double inner = 0;
    for (int j = 0; j < 3; ++j) {
      inner += a[i][j] * (x[j] - p[i][j]) * (x[j] - p[i][j]);
    }
    sum += alpha[i] * std::exp(-inner);
  }
  return -sum;
}

std::vector<TestFunction> test_functions() {
  return {{"Branin",
           {{"x1", "x2"}, Eigen::Vector2d(-5, 0), Eigen::Vector2d(10, 15)},
           0.397887357729739,
           branin},
          {"Hartmann-3",
           {{"x1", "x2", "x3"}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()},
           -3.86278214782076,
           hartmann3}};
}

struct Settings {
  int repetitions = 20;
  int evaluations = 30;
  int initial = 0;
  int pending = 3;
  unsigned threads = 2;
  std::uint64_t seed = 1;
};

struct Method {
  std::string name;
  // Best value found within the budget, for one repetition's seed.
  std::function<double(const TestFunction&, std::uint64_t seed)> run;
};

Eigen::VectorXd evaluate(const TestFunction& fn, const Eigen::MatrixXd& x) {
  Eigen::VectorXd y(x.rows());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    y[i] = fn.f(x.row(i).transpose());
  }
  return y;
}

int initial_size(const Settings& s, const TestFunction& fn) {
  return s.initial > 0 ? s.initial : static_cast<int>(2 * fn.space.dimension() + 2);
}

void append(Eigen::MatrixXd& x, Eigen::VectorXd& y, const Eigen::VectorXd& point, double value) {
  x.conservativeResize(x.rows() + 1, Eigen::NoChange);
  x.row(x.rows() - 1) = point.transpose();
  y.conservativeResize(y.size() + 1);
  y[y.size() - 1] = value;
}

double sequential_ei(const Settings& s, const TestFunction& fn, std::uint64_t seed) {
  Eigen::MatrixXd x = optimize::latin_hypercube(fn.space, initial_size(s, fn), seed, 10);
  Eigen::VectorXd y = evaluate(fn, x);
  const Eigen::MatrixXd none(0, fn.space.dimension());
  while (x.rows() < s.evaluations) {
    const optimize::Proposal p =
        optimize::propose(fn.space, x, y, none, 1, {}, CounterRng(seed, x.rows()).next());
    append(x, y, p.points.row(0).transpose(), fn.f(p.points.row(0).transpose()));
  }
  return y.minCoeff();
}

// pending + 1 workers: the oldest running point finishes, then a new one is proposed while the
// other `pending` still run.
double async_ei(const Settings& s, optimize::PendingStrategy strategy, const TestFunction& fn,
                std::uint64_t seed) {
  optimize::ProposerOptions options;
  options.pending = strategy;
  Eigen::MatrixXd x = optimize::latin_hypercube(fn.space, initial_size(s, fn), seed, 10);
  Eigen::VectorXd y = evaluate(fn, x);
  const Eigen::Index d = fn.space.dimension();
  std::deque<Eigen::VectorXd> running;
  auto launched = static_cast<int>(x.rows());
  const int workers = std::min(s.pending + 1, s.evaluations - launched);
  if (workers > 0) {
    const optimize::Proposal first = optimize::propose(
        fn.space, x, y, Eigen::MatrixXd(0, d), workers, options, CounterRng(seed, x.rows()).next());
    for (Eigen::Index i = 0; i < first.points.rows(); ++i) {
      running.push_back(first.points.row(i).transpose());
    }
    launched += workers;
  }
  while (!running.empty()) {
    const Eigen::VectorXd done = running.front();
    running.pop_front();
    append(x, y, done, fn.f(done));
    if (launched < s.evaluations) {
      Eigen::MatrixXd pending(static_cast<Eigen::Index>(running.size()), d);
      for (std::size_t i = 0; i < running.size(); ++i) {
        pending.row(static_cast<Eigen::Index>(i)) = running[i].transpose();
      }
      const optimize::Proposal p =
          optimize::propose(fn.space, x, y, pending, 1, options, CounterRng(seed, x.rows()).next());
      running.push_back(p.points.row(0).transpose());
      ++launched;
    }
  }
  return y.minCoeff();
}

double random_search(const Settings& s, const TestFunction& fn, std::uint64_t seed) {
  CounterRng rng(seed, 1000);
  double best = INFINITY;
  Eigen::VectorXd point(fn.space.dimension());
  for (int i = 0; i < s.evaluations; ++i) {
    for (Eigen::Index k = 0; k < point.size(); ++k) {
      point[k] = rng.uniform(fn.space.lower[k], fn.space.upper[k]);
    }
    best = std::min(best, fn.f(point));
  }
  return best;
}

double lhs_alone(const Settings& s, const TestFunction& fn, std::uint64_t seed) {
  return evaluate(fn, optimize::latin_hypercube(fn.space, s.evaluations, seed + 1, 10)).minCoeff();
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  s.repetitions = std::atoi(take_flag(argc, argv, "repetitions", "20").c_str());
  s.evaluations = std::atoi(take_flag(argc, argv, "evaluations", "30").c_str());
  s.initial = std::atoi(take_flag(argc, argv, "initial", "0").c_str());
  s.pending = std::atoi(take_flag(argc, argv, "pending", "3").c_str());
  s.threads = static_cast<unsigned>(std::atoi(take_flag(argc, argv, "threads", "2").c_str()));
  s.seed = std::strtoull(take_flag(argc, argv, "seed", "1").c_str(), nullptr, 10);
  if (argc > 1 || s.repetitions < 1 || s.evaluations < 3 || s.initial < 0 ||
      s.initial >= s.evaluations || s.pending < 1 || s.threads < 1) {
    std::cerr << "usage: tune_bench [--repetitions=N>=1] [--evaluations=N>=3] "
                 "[--initial=N (0: 2d+2)] [--pending=N>=1] [--threads=N>=1] [--seed=N]\n";
    return 2;
  }

  std::vector<Method> methods;
  std::size_t default_async = 0;
  methods.push_back({"GP-EI", [&](const TestFunction& fn, std::uint64_t seed) {
                       return sequential_ei(s, fn, seed);
                     }});
  for (optimize::PendingStrategy strategy :
       {optimize::PendingStrategy::kConstantLiarMin, optimize::PendingStrategy::kConstantLiarMean,
        optimize::PendingStrategy::kConstantLiarMax, optimize::PendingStrategy::kKrigingBeliever}) {
    if (strategy == optimize::ProposerOptions{}.pending) {
      default_async = methods.size();
    }
    methods.push_back({"GP-EI async, " + std::to_string(s.pending) + " pending, " +
                           to_string(strategy) +
                           (strategy == optimize::ProposerOptions{}.pending ? " (default)" : ""),
                       [&, strategy](const TestFunction& fn, std::uint64_t seed) {
                         return async_ei(s, strategy, fn, seed);
                       }});
  }
  const std::size_t random = methods.size();
  methods.push_back({"random search", [&](const TestFunction& fn, std::uint64_t seed) {
                       return random_search(s, fn, seed);
                     }});
  methods.push_back({"Latin hypercube alone", [&](const TestFunction& fn, std::uint64_t seed) {
                       return lhs_alone(s, fn, seed);
                     }});

  std::printf(
      "Median simple regret after %d evaluations over %d repetitions (seed %llu; GP-EI "
      "initial design %s)\n\n",
      s.evaluations, s.repetitions, static_cast<unsigned long long>(s.seed),
      s.initial > 0 ? std::to_string(s.initial).c_str() : "2d + 2");
  std::printf("| function | method | median regret | quartiles | s per run |\n");
  std::printf("|---|---|---:|---|---:|\n");
  std::vector<std::string> ratios;
  const std::vector<TestFunction> functions = test_functions();
  for (std::size_t f = 0; f < functions.size(); ++f) {
    const TestFunction& fn = functions[f];
    std::vector<double> medians;
    for (const Method& m : methods) {
      std::vector<double> regret(static_cast<std::size_t>(s.repetitions));
      const auto start = std::chrono::steady_clock::now();
      acas::offline::parallel_for(
          regret.size(), s.threads, [&](std::size_t begin, std::size_t end, unsigned) {
            for (std::size_t r = begin; r < end; ++r) {
              const std::uint64_t seed = CounterRng(s.seed, f * 1000003 + r).next();
              regret[r] = std::max(0.0, m.run(fn, seed) - fn.optimum);
            }
          });
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() *
          s.threads / s.repetitions;
      medians.push_back(quantile(regret, 0.5));
      std::printf("| %s | %s | %.3g | %.3g - %.3g | %.2f |\n", fn.name, m.name.c_str(),
                  medians.back(), quantile(regret, 0.25), quantile(regret, 0.75), seconds);
      std::fflush(stdout);
    }
    char line[200];
    std::snprintf(line, sizeof line,
                  "%s: random search / GP-EI = %.3gx; random search / GP-EI async (default) = "
                  "%.3gx; Latin hypercube / GP-EI = %.3gx",
                  fn.name, medians[random] / medians[0], medians[random] / medians[default_async],
                  medians[random + 1] / medians[0]);
    ratios.emplace_back(line);
  }
  std::printf("\n");
  for (const std::string& r : ratios) {
    std::printf("%s\n", r.c_str());
  }
  return 0;
}
