#include "offline/llcem/model.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace acas::offline::llcem {

namespace {

// Bins per variable and numbers per network beyond which a file is refused rather than
// allocated: cor_v1 has at most 12 bins and 21,193 numbers.
constexpr std::uint32_t kMaxBins = 1000;
constexpr std::uint64_t kMaxTableNumbers = 100'000'000;

constexpr std::array<const char*, 10> kSections = {
    "labels_initial", "G_initial",    "r_initial",    "N_initial",  "labels_transition",
    "G_transition",   "r_transition", "N_transition", "boundaries", "resample_rates"};

struct Line {
  std::size_t number = 0;  // 1-based line of the file
  std::string_view text;
};

struct Token {
  std::string_view text;
  std::size_t line = 0;
  std::size_t column = 0;  // 1-based token of its line
};

std::string_view trim(std::string_view s, std::string_view chars = " \t\r\n\f\v") {
  const std::size_t b = s.find_first_not_of(chars);
  if (b == std::string_view::npos) {
    return {};
  }
  return s.substr(b, s.find_last_not_of(chars) - b + 1);
}

std::vector<std::string_view> split_whitespace(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i])) != 0) {
      ++i;
    }
    std::size_t j = i;
    while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j])) == 0) {
      ++j;
    }
    if (j > i) {
      out.push_back(s.substr(i, j - i));
    }
    i = j;
  }
  return out;
}

// One section of the file: its header's line and its non-blank data lines. Every complaint about
// its content goes through fail(), so each names the source, the section and the position.
class Section {
 public:
  Section(const std::string& source, std::string name, std::size_t header_line)
      : source_(source), name_(std::move(name)), header_line_(header_line) {}

  const std::string& name() const { return name_; }
  const std::vector<Line>& lines() const { return lines_; }
  void add(Line line) { lines_.push_back(line); }

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(source_ + ": section " + name_ + " (line " +
                             std::to_string(header_line_) + "): " + what);
  }
  [[noreturn]] void fail(const Token& t, const std::string& what) const {
    throw std::runtime_error(source_ + ": section " + name_ + ", line " + std::to_string(t.line) +
                             ", token " + std::to_string(t.column) + " \"" + std::string(t.text) +
                             "\": " + what);
  }
  [[noreturn]] void fail(const Line& l, const std::string& what) const {
    throw std::runtime_error(source_ + ": section " + name_ + ", line " + std::to_string(l.number) +
                             ": " + what);
  }

  std::vector<Token> tokens(const Line& line) const {
    std::vector<Token> out;
    for (const std::string_view t : split_whitespace(line.text)) {
      out.push_back({t, line.number, out.size() + 1});
    }
    return out;
  }
  std::vector<Token> tokens() const {
    std::vector<Token> out;
    for (const Line& l : lines_) {
      for (const Token& t : tokens(l)) {
        out.push_back(t);
      }
    }
    return out;
  }

  double number(const Token& t) const {
    double v = 0.0;
    const char* end = t.text.data() + t.text.size();
    const auto [ptr, ec] = std::from_chars(t.text.data(), end, v);
    if (ec != std::errc() || ptr != end || !std::isfinite(v)) {
      fail(t, "not a finite number");
    }
    return v;
  }
  std::uint32_t positive_integer(const Token& t, std::uint32_t max) const {
    std::uint32_t v = 0;
    const char* end = t.text.data() + t.text.size();
    const auto [ptr, ec] = std::from_chars(t.text.data(), end, v);
    if (ec != std::errc() || ptr != end || v == 0 || v > max) {
      fail(t, "not an integer in 1.." + std::to_string(max));
    }
    return v;
  }

 private:
  const std::string& source_;
  std::string name_;
  std::size_t header_line_;
  std::vector<Line> lines_;
};

// The file split at its headers. [R] em_read takes any line holding '#' for a header and refuses
// names it does not know (SPEC 1.1); so does this.
std::vector<Section> split_sections(std::string_view text, const std::string& source) {
  std::vector<Section> sections;
  std::size_t number = 0;
  std::size_t at = 0;
  while (at <= text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string_view::npos) {
      end = text.size();
    }
    std::string_view line = text.substr(at, end - at);
    at = end + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) {
      const std::string name(trim(line.substr(hash + 1)));
      if (std::find(kSections.begin(), kSections.end(), name) == kSections.end()) {
        std::string known;
        for (const char* k : kSections) {
          known += (known.empty() ? "" : ", ") + std::string(k);
        }
        throw std::runtime_error(source + ": line " + std::to_string(number) +
                                 ": unknown section \"" + name + "\" (a header line is '# NAME', " +
                                 "NAME one of " + known + ")");
      }
      for (const Section& s : sections) {
        if (s.name() == name) {
          throw std::runtime_error(source + ": line " + std::to_string(number) + ": section " +
                                   name + " appears a second time");
        }
      }
      sections.emplace_back(source, name, number);
    } else if (!trim(line).empty()) {
      if (sections.empty()) {
        throw std::runtime_error(source + ": line " + std::to_string(number) +
                                 ": data before the first section header ('# labels_initial')");
      }
      sections.back().add({number, line});
    }
  }
  return sections;
}

const Section& find(const std::vector<Section>& sections, const std::string& name,
                    const std::string& source) {
  for (const Section& s : sections) {
    if (s.name() == name) {
      return s;
    }
  }
  throw std::runtime_error(source + ": section " + name + " is missing (a line '# " + name + "')");
}

// Comma-separated, each trimmed of spaces and double quotes (SPEC 1.1).
std::vector<std::string> read_labels(const Section& s) {
  std::string joined;
  for (const Line& l : s.lines()) {
    joined += std::string(l.text) + " ";
  }
  std::vector<std::string> labels;
  std::size_t at = 0;
  while (at <= joined.size()) {
    std::size_t comma = joined.find(',', at);
    if (comma == std::string::npos) {
      comma = joined.size();
    }
    const std::string label(trim(trim(std::string_view(joined).substr(at, comma - at)), " \t\""));
    if (label.empty()) {
      s.fail("label " + std::to_string(labels.size() + 1) + " is empty");
    }
    labels.push_back(label);
    at = comma + 1;
  }
  return labels;
}

// G[p][c] = 1 for an edge p -> c; returns the parents of each variable in ascending order.
std::vector<std::vector<std::uint32_t>> read_graph(const Section& s, std::size_t n) {
  if (s.lines().size() != n) {
    s.fail(std::to_string(s.lines().size()) + " rows, but there are " + std::to_string(n) +
           " variables (one row of " + std::to_string(n) + " 0/1 entries per variable)");
  }
  std::vector<std::vector<std::uint32_t>> parents(n);
  for (std::size_t p = 0; p < n; ++p) {
    const std::vector<Token> row = s.tokens(s.lines()[p]);
    if (row.size() != n) {
      s.fail(s.lines()[p], std::to_string(row.size()) + " entries, expected " + std::to_string(n));
    }
    for (std::size_t c = 0; c < n; ++c) {
      if (row[c].text == "1") {
        parents[c].push_back(static_cast<std::uint32_t>(p));
      } else if (row[c].text != "0") {
        s.fail(row[c], "an edge entry must be 0 or 1");
      }
    }
  }
  return parents;
}

std::vector<std::uint32_t> read_bins(const Section& s, std::size_t n) {
  const std::vector<Token> tokens = s.tokens();
  if (tokens.size() != n) {
    s.fail(std::to_string(tokens.size()) + " numbers, but there are " + std::to_string(n) +
           " variables");
  }
  std::vector<std::uint32_t> bins;
  for (const Token& t : tokens) {
    bins.push_back(s.positive_integer(t, kMaxBins));
  }
  return bins;
}

// Kahn's algorithm taking the lowest ready index first: the order of SPEC 3.2.
std::vector<std::uint32_t> topological_order(const Section& graph, const Network& net) {
  const std::size_t n = net.size();
  std::vector<std::size_t> waiting(n);
  std::vector<std::vector<std::uint32_t>> children(n);
  for (std::uint32_t c = 0; c < n; ++c) {
    waiting[c] = net.parents[c].size();
    for (const std::uint32_t p : net.parents[c]) {
      children[p].push_back(c);
    }
  }
  std::vector<std::uint32_t> order;
  std::vector<bool> done(n, false);
  while (order.size() < n) {
    std::uint32_t next = 0;
    while (next < n && (done[next] || waiting[next] > 0)) {
      ++next;
    }
    if (next == n) {
      std::string left;
      for (std::uint32_t v = 0; v < n; ++v) {
        if (!done[v]) {
          left += (left.empty() ? "" : ", ") + std::to_string(v + 1) + " \"" + net.labels[v] + "\"";
        }
      }
      graph.fail("the graph has a cycle: no order of variables " + left +
                 " puts every parent before its children");
    }
    done[next] = true;
    order.push_back(next);
    for (const std::uint32_t c : children[next]) {
      --waiting[c];
    }
  }
  return order;
}

// Column-major r x q blocks, one per variable from first_table on (SPEC 1.2).
void read_counts(const Section& s, Network& net) {
  std::uint64_t needed = 0;
  net.table_offset.assign(net.size(), 0);
  for (std::uint32_t v = net.first_table; v < net.size(); ++v) {
    net.table_offset[v] = needed;
    std::uint64_t q = 1;
    for (const std::uint32_t p : net.parents[v]) {
      q *= net.bins[p];
      if (q > kMaxTableNumbers) {
        s.fail("variable " + std::to_string(v + 1) + " \"" + net.labels[v] +
               "\" has more parent configurations than this reader accepts");
      }
    }
    needed += q * net.bins[v];
    if (needed > kMaxTableNumbers) {
      s.fail("the tables would hold more than " + std::to_string(kMaxTableNumbers) + " numbers");
    }
  }
  // Every token a count first, so that a malformed one is named wherever it is.
  const std::vector<Token> tokens = s.tokens();
  net.counts.reserve(tokens.size());
  for (const Token& t : tokens) {
    const double c = s.number(t);
    if (c < 0.0) {
      s.fail(t, "a count must not be negative");
    }
    net.counts.push_back(c);
  }
  const std::string mismatch = std::to_string(tokens.size()) +
                               " numbers, but the bins and parents need " + std::to_string(needed) +
                               " (the sum over variables of r times the product of the parents' r)";
  if (tokens.size() > needed) {
    s.fail(tokens[needed], mismatch + "; this is the first one too many");
  }
  if (tokens.size() < needed) {
    std::string short_of;
    for (std::uint32_t v = net.first_table; v < net.size() && short_of.empty(); ++v) {
      const std::uint64_t end = net.table_offset[v] + net.bins[v] * net.columns(v);
      if (tokens.size() < end) {
        short_of = "; the table of variable " + std::to_string(v + 1) + " \"" + net.labels[v] +
                   "\" (r = " + std::to_string(net.bins[v]) +
                   ", q = " + std::to_string(net.columns(v)) + ") is incomplete";
      }
    }
    s.fail(mismatch + short_of);
  }
}

// Transition labels 1..n are the initial ones, a dynamic one suffixed "(t)"; the rest are
// "X(t+1)" and advance the initial variable "X" (SPEC 1.1, temporal map).
std::vector<std::uint32_t> temporal_map(const Section& s, const Network& initial,
                                        const Network& transition) {
  const std::size_t n = initial.size();
  if (transition.size() <= n) {
    s.fail(std::to_string(transition.size()) + " labels: the transition network needs the " +
           std::to_string(n) + " initial variables and at least one X(t+1)");
  }
  const auto base_of = [](const std::string& label, std::string_view suffix) {
    return label.size() >= suffix.size() && label.ends_with(suffix)
               ? std::string(trim(std::string_view(label).substr(0, label.size() - suffix.size())))
               : std::string();
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& label = transition.labels[i];
    if (label != initial.labels[i] && base_of(label, "(t)") != initial.labels[i]) {
      s.fail("label " + std::to_string(i + 1) + " \"" + label + "\" is not the initial \"" +
             initial.labels[i] + "\" (or \"" + initial.labels[i] + "(t)\")");
    }
  }
  std::vector<std::uint32_t> advances;
  for (std::size_t i = n; i < transition.size(); ++i) {
    const std::string base = base_of(transition.labels[i], "(t+1)");
    const auto it = std::find(initial.labels.begin(), initial.labels.end(), base);
    if (base.empty() || it == initial.labels.end()) {
      s.fail("label " + std::to_string(i + 1) + " \"" + transition.labels[i] +
             "\" is not \"X(t+1)\" for an initial variable X");
    }
    const auto v = static_cast<std::uint32_t>(it - initial.labels.begin());
    if (std::find(advances.begin(), advances.end(), v) != advances.end()) {
      s.fail("label " + std::to_string(i + 1) + " \"" + transition.labels[i] + "\" advances \"" +
             base + "\" a second time");
    }
    advances.push_back(v);
  }
  return advances;
}

void read_boundaries(const Section& s, Model& m) {
  const Network& net = m.initial;
  if (s.lines().size() != net.size()) {
    s.fail(std::to_string(s.lines().size()) + " lines, but there are " +
           std::to_string(net.size()) + " initial variables (one line each: '*' or r + 1 edges)");
  }
  for (std::uint32_t v = 0; v < net.size(); ++v) {
    const Line& line = s.lines()[v];
    const std::vector<Token> tokens = s.tokens(line);
    const std::string who = "variable " + std::to_string(v + 1) + " \"" + net.labels[v] + "\"";
    std::vector<double> edges;
    std::uint32_t zero = Model::kNoZeroBin;
    if (!(tokens.size() == 1 && tokens[0].text == "*")) {
      if (tokens.size() != net.bins[v] + 1) {
        s.fail(line, who + ": " + std::to_string(tokens.size()) + " edges, but its " +
                         std::to_string(net.bins[v]) + " bins need " +
                         std::to_string(net.bins[v] + 1) + " (or '*' for a categorical variable)");
      }
      for (const Token& t : tokens) {
        edges.push_back(s.number(t));
        if (edges.size() > 1 && !(edges.back() > edges[edges.size() - 2])) {
          s.fail(t, who + ": bin edges must ascend");
        }
      }
      for (std::uint32_t k = 0; k + 1 < edges.size(); ++k) {
        zero = edges[k] < 0.0 && edges[k + 1] > 0.0 ? k : zero;
      }
    }
    m.edges.push_back(std::move(edges));
    m.zero_bin.push_back(zero);
  }
}

void read_resample_rates(const Section& s, Model& m) {
  const std::vector<Token> tokens = s.tokens();
  if (tokens.size() != m.initial.size()) {
    s.fail(std::to_string(tokens.size()) + " numbers, but there are " +
           std::to_string(m.initial.size()) + " initial variables");
  }
  for (const Token& t : tokens) {
    const double rate = s.number(t);
    if (rate < 0.0 || rate > 1.0) {
      s.fail(t, "a resample rate is a probability per second, in [0, 1]");
    }
    m.resample_rates.push_back(rate);
  }
}

Network read_network(const std::vector<Section>& sections, const std::string& suffix,
                     const std::string& source) {
  Network net;
  net.labels = read_labels(find(sections, "labels_" + suffix, source));
  const Section& graph = find(sections, "G_" + suffix, source);
  net.parents = read_graph(graph, net.size());
  net.bins = read_bins(find(sections, "r_" + suffix, source), net.size());
  net.order = topological_order(graph, net);
  return net;
}

}  // namespace

std::uint64_t Network::columns(std::uint32_t v) const {
  std::uint64_t q = 1;
  for (const std::uint32_t p : parents[v]) {
    q *= bins[p];
  }
  return q;
}

std::uint64_t Network::column(std::uint32_t v, std::span<const std::uint32_t> x) const {
  std::uint64_t j = 0;
  std::uint64_t stride = 1;
  for (const std::uint32_t p : parents[v]) {
    j += x[p] * stride;
    stride *= bins[p];
  }
  return j;
}

std::span<const double> Network::counts_of(std::uint32_t v, std::uint64_t column) const {
  return {counts.data() + table_offset[v] + column * bins[v], bins[v]};
}

std::span<const double> Network::table(std::uint32_t v) const {
  return {counts.data() + table_offset[v], bins[v] * columns(v)};
}

std::uint32_t Model::variable(std::string_view label) const {
  const auto it = std::find(initial.labels.begin(), initial.labels.end(), label);
  if (it == initial.labels.end()) {
    throw std::invalid_argument("the model has no initial variable \"" + std::string(label) + "\"");
  }
  return static_cast<std::uint32_t>(it - initial.labels.begin());
}

Model parse_model(std::string_view text, const std::string& source) {
  const std::vector<Section> sections = split_sections(text, source);
  Model m;
  m.initial = read_network(sections, "initial", source);
  m.initial.first_table = 0;
  read_counts(find(sections, "N_initial", source), m.initial);

  m.transition = read_network(sections, "transition", source);
  const std::uint32_t n = static_cast<std::uint32_t>(m.initial.size());
  m.advances = temporal_map(find(sections, "labels_transition", source), m.initial, m.transition);
  const Section& r = find(sections, "r_transition", source);
  const std::vector<Token> r_tokens = r.tokens();
  for (std::uint32_t v = 0; v < m.transition.size(); ++v) {
    const std::uint32_t same = v < n ? v : m.advances[v - n];
    if (m.transition.bins[v] != m.initial.bins[same]) {
      r.fail(r_tokens[v], "variable " + std::to_string(v + 1) + " \"" + m.transition.labels[v] +
                              "\" must have the " + std::to_string(m.initial.bins[same]) +
                              " bins of \"" + m.initial.labels[same] + "\" in r_initial");
    }
  }
  const Section& g = find(sections, "G_transition", source);
  for (std::uint32_t v = 0; v < n; ++v) {
    if (!m.transition.parents[v].empty()) {
      g.fail("variable " + std::to_string(v + 1) + " \"" + m.transition.labels[v] +
             "\" has parents, but only the X(t+1) variables have a table in N_transition");
    }
  }
  m.transition.first_table = n;
  read_counts(find(sections, "N_transition", source), m.transition);

  read_boundaries(find(sections, "boundaries", source), m);
  read_resample_rates(find(sections, "resample_rates", source), m);
  return m;
}

Model load_model(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path.string() +
                             ": cannot open the encounter model (give --model FILE)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_model(text.str(), path.string());
}

std::filesystem::path default_model_path() {
  return ACAS_LLCEM_DEFAULT_MODEL;
}

}  // namespace acas::offline::llcem
