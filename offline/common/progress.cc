#include "offline/common/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace acas::offline {
namespace {

using std::chrono::steady_clock;

constexpr std::chrono::milliseconds kRedrawInterval{100};
// Shorter than this, two samples would make the rate jitter without adding information.
constexpr std::chrono::milliseconds kSampleInterval{100};
constexpr double kRateTimeConstantS = 10.0;
constexpr std::size_t kBarWidth = 24;

double seconds(steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

int fd_of(const std::ostream& out) {
  if (&out == &std::cerr || &out == &std::clog) {
    return STDERR_FILENO;
  }
  if (&out == &std::cout) {
    return STDOUT_FILENO;
  }
  return -1;
}

bool is_terminal(int fd) {
  if (fd < 0 || ::isatty(fd) == 0) {
    return false;
  }
  const char* term = std::getenv("TERM");
  return term != nullptr && *term != '\0' && std::strcmp(term, "dumb") != 0;
}

// A line longer than the terminal wraps, and '\r' then redraws only its last row.
std::size_t terminal_width(int fd) {
  winsize size{};
  if (fd >= 0 && ::ioctl(fd, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) {
    return size.ws_col;
  }
  if (const char* columns = std::getenv("COLUMNS")) {
    const long n = std::strtol(columns, nullptr, 10);
    if (n > 0) {
      return static_cast<std::size_t>(n);
    }
  }
  return 80;
}

// Status text comes from the caller; a newline in it would break the one-line display.
std::string one_line(std::string_view text) {
  std::string out(text);
  std::replace_if(
      out.begin(), out.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return out;
}

std::string fit(std::string line, std::size_t width) {
  if (line.size() <= width) {
    return line;
  }
  std::size_t cut = width;
  while (cut > 0 && (static_cast<unsigned char>(line[cut]) & 0xC0) == 0x80) {
    --cut;
  }
  line.resize(cut);
  return line;
}

std::string printf_string(const char* format, double value, const char* suffix) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value, suffix);
  return buffer;
}

}  // namespace

std::string format_count(double value) {
  if (!std::isfinite(value) || value < 0) {
    return "--";
  }
  if (value < 999.5) {
    if (std::trunc(value) == value || value >= 99.95) {
      return printf_string("%.0f%s", value, "");
    }
    return printf_string(value < 0.995 ? "%.2f%s" : "%.1f%s", value, "");
  }
  static constexpr const char* kSuffixes[] = {"", "k", "M", "G", "T", "P", "E"};
  std::size_t i = 0;
  while (value >= 999.5 && i + 1 < std::size(kSuffixes)) {
    value /= 1000;
    ++i;
  }
  return printf_string(value < 99.95 ? "%.1f%s" : "%.0f%s", value, kSuffixes[i]);
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) {
    return "--";
  }
  if (s < 9.95) {
    return printf_string("%.1fs%s", s, "");
  }
  const long long r = std::llround(s);
  char buffer[64];
  if (r < 60) {
    std::snprintf(buffer, sizeof buffer, "%llds", r);
  } else if (r < 3600) {
    std::snprintf(buffer, sizeof buffer, "%lldm%02llds", r / 60, r % 60);
  } else if (r < 86400) {
    std::snprintf(buffer, sizeof buffer, "%lldh%02lldm", r / 3600, r % 3600 / 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lldd%02lldh", r / 86400, r % 86400 / 3600);
  }
  return buffer;
}

Progress::Progress(std::string label, std::uint64_t total, std::ostream& out,
                   std::optional<bool> force_terminal)
    : Progress(std::move(label), total, out, force_terminal, [] { return steady_clock::now(); }) {}

Progress::Progress(std::string label, std::uint64_t total, std::ostream& out,
                   std::optional<bool> force_terminal, Clock clock,
                   steady_clock::duration plain_interval)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      terminal_(force_terminal.value_or(is_terminal(fd_of(out)))),
      width_(terminal_width(fd_of(out))),
      clock_(std::move(clock)),
      plain_interval_(plain_interval),
      start_(clock_()),
      last_sample_(start_),
      last_draw_(start_) {}

Progress::~Progress() {
  if (terminal_ && drawn_ && !finished_) {
    out_ << '\n' << std::flush;
  }
}

// An exponential moving average of the rate, weighted by time and normalised by the weight so
// far: at first it is the mean rate since the start, later that of the last ~10 s.
void Progress::sample(steady_clock::time_point now, std::uint64_t done) {
  const double dt = seconds(now - last_sample_);
  if (now - last_sample_ < kSampleInterval) {
    return;
  }
  const double units =
      done >= sampled_done_ ? static_cast<double>(done - sampled_done_) : 0.0;  // a restart
  const double decay = std::exp(-dt / kRateTimeConstantS);
  weighted_units_ = weighted_units_ * decay + units;
  weighted_time_ = weighted_time_ * decay + dt;
  rate_ = weighted_units_ / weighted_time_;
  has_rate_ = true;
  last_sample_ = now;
  sampled_done_ = done;
}

void Progress::update(std::uint64_t done, std::string_view status) {
  if (finished_) {
    return;
  }
  done_ = done;
  const auto now = clock_();
  sample(now, done);
  if (terminal_ ? (!drawn_ || now - last_draw_ >= kRedrawInterval)
                : now - last_draw_ >= plain_interval_) {
    draw(now, status);
  }
}

std::string Progress::numbers() const {
  std::string text = format_count(static_cast<double>(done_));
  if (total_ > 0) {
    text += "/" + format_count(static_cast<double>(total_));
  }
  return text;
}

std::string Progress::bar_and_percent() const {
  const double fraction = std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_));
  const auto filled = static_cast<std::size_t>(fraction * kBarWidth);
  return "[" + std::string(filled, '#') + std::string(kBarWidth - filled, '.') + "] " +
         printf_string("%3.0f%%%s", std::floor(fraction * 100), "");
}

void Progress::draw(steady_clock::time_point now, std::string_view status) {
  last_draw_ = now;
  drawn_ = true;
  const std::string rate = has_rate_ ? format_count(rate_) + "/s" : "--/s";
  std::string eta;
  if (total_ > 0) {
    const double left = done_ >= total_ ? 0.0 : static_cast<double>(total_ - done_);
    eta = "ETA " + (left == 0 ? format_duration(0)
                              : (has_rate_ && rate_ > 0 ? format_duration(left / rate_) : "--"));
  }
  const std::string text = one_line(status);
  if (terminal_) {
    std::string line = label_ + " " + (total_ > 0 ? bar_and_percent() + " " : "") + numbers() +
                       "  " + rate + (eta.empty() ? "" : "  " + eta) +
                       (text.empty() ? "" : "  " + text);
    out_ << '\r' << fit(std::move(line), width_ - 1) << "\x1b[K" << std::flush;
    return;
  }
  std::string line = label_ + ": " + numbers();
  if (total_ > 0) {
    line += printf_string(
        " (%.0f%%%s)",
        std::floor(std::min(1.0, static_cast<double>(done_) / static_cast<double>(total_)) * 100),
        "");
  }
  line += ", " + rate + (eta.empty() ? "" : ", " + eta) + (text.empty() ? "" : ", " + text);
  out_ << line << '\n' << std::flush;
}

void Progress::finish(std::string_view status) {
  if (finished_) {
    return;
  }
  finished_ = true;
  const double elapsed = seconds(clock_() - start_);
  const std::string mean =
      elapsed > 0 ? format_count(static_cast<double>(done_) / elapsed) + "/s mean" : "--/s mean";
  const std::string text = one_line(status);
  if (terminal_) {
    std::string line = label_ + " " + (total_ > 0 ? bar_and_percent() + " " : "") + numbers() +
                       " in " + format_duration(elapsed) + ", " + mean +
                       (text.empty() ? "" : "  " + text);
    out_ << '\r' << fit(std::move(line), width_ - 1) << "\x1b[K\n" << std::flush;
    return;
  }
  out_ << label_ << ": finished " << numbers() << " in " << format_duration(elapsed) << ", " << mean
       << (text.empty() ? "" : ", " + text) << '\n'
       << std::flush;
}

}  // namespace acas::offline
