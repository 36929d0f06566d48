// Long work shows progress (DESIGN.md, offline rules): on a terminal one line redrawn in place with
// a bar, done/total, a smoothed rate and the ETA; in CI and pipes, where '\r' redraws would pile
// up as noise in the log, a plain line at most every `plain_interval`.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

namespace acas::offline {

class Progress {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;

  // label: e.g. "train"; total: units of work (0 when unknown: no bar, percentage or ETA).
  // force_terminal: redraw mode (true) or plain lines (false) regardless of the environment;
  // unset, redraw mode is chosen when `out` is std::cerr/std::clog (std::cout) writing to a
  // terminal whose TERM is set and not "dumb".
  Progress(std::string label, std::uint64_t total, std::ostream& out = std::cerr,
           std::optional<bool> force_terminal = std::nullopt);
  // For tests: time comes from `clock`.
  Progress(std::string label, std::uint64_t total, std::ostream& out,
           std::optional<bool> force_terminal, Clock clock,
           std::chrono::steady_clock::duration plain_interval = std::chrono::seconds(10));
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // Ends a redrawn line left unfinished (an exception unwinding through the work), so that the
  // error message that follows starts on a line of its own.
  ~Progress();

  // Cheap enough to call per unit: it reads the clock and draws at most ~10 times a second.
  // `status` is free text shown after the numbers (e.g. "loss 0.031").
  void update(std::uint64_t done, std::string_view status = {});
  // The final line: the last `done` reported, total time and mean rate, then a newline. Later
  // calls to update() or finish() do nothing.
  void finish(std::string_view status = {});

  // The smoothed rate (units/s) the display shows; 0 before the first sample.
  double rate() const { return rate_; }

 private:
  void sample(std::chrono::steady_clock::time_point now, std::uint64_t done);
  void draw(std::chrono::steady_clock::time_point now, std::string_view status);
  std::string numbers() const;
  std::string bar_and_percent() const;

  std::string label_;
  std::uint64_t total_;
  std::ostream& out_;
  bool terminal_;
  std::size_t width_;
  Clock clock_;
  std::chrono::steady_clock::duration plain_interval_;

  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_sample_;
  std::chrono::steady_clock::time_point last_draw_;
  std::uint64_t done_ = 0;
  std::uint64_t sampled_done_ = 0;
  double weighted_units_ = 0;
  double weighted_time_ = 0;
  double rate_ = 0;
  bool has_rate_ = false;
  bool drawn_ = false;
  bool finished_ = false;
};

// How the reporter writes numbers, exposed for tests: 999, 1.2k, 12.3k, 123k, 4.5M, ...
std::string format_count(double value);
// Seconds as 4.2s, 45s, 3m05s, 2h03m, 3d04h.
std::string format_duration(double seconds);

}  // namespace acas::offline
