// The MIT Lincoln Laboratory correlated encounter model (LLCEM) as a file describes it: the initial
// and transition Bayesian networks, the bin boundaries and the within-bin resample rates.
// data/encounter-models/SPEC.md section 1 is the format; this reader accepts any file in it (not
// only cor_v1.txt) and refuses one whose parts do not fit together, naming the section, the line
// and the token.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace acas::offline::llcem {

// One network: variables with r_i bins, parents in ascending index (SPEC 1.2), and the counts N
// of the variables that have a table, each an r_i x q_i column-major block.
struct Network {
  std::vector<std::string> labels;
  std::vector<std::uint32_t> bins;                  // r_i
  std::vector<std::vector<std::uint32_t>> parents;  // ascending
  std::vector<std::uint32_t> order;                 // topological, lowest index first (Kahn)
  std::uint32_t first_table = 0;                    // variables from here on have a table
  std::vector<std::uint64_t> table_offset;          // per variable; unused below first_table
  std::vector<double> counts;

  std::size_t size() const { return labels.size(); }
  bool has_table(std::uint32_t v) const { return v >= first_table; }
  std::uint64_t columns(std::uint32_t v) const;  // q_v: the product of the parents' bins
  // The 0-based column j of SPEC 1.2 for the parent bins in `bins` (0-based, indexed like the
  // network's variables): the lowest-index parent varies fastest.
  std::uint64_t column(std::uint32_t v, std::span<const std::uint32_t> bins) const;
  std::span<const double> counts_of(std::uint32_t v, std::uint64_t column) const;
  std::span<const double> table(std::uint32_t v) const;  // all r_v * q_v counts
};

struct Model {
  Network initial;
  // The first initial.size() variables are the initial ones at time t; the rest (with a table)
  // are the dynamic variables at t + 1.
  Network transition;
  // Per initial variable: r + 1 ascending edges, or empty for a categorical one ('*').
  std::vector<std::vector<double>> edges;
  // Per initial variable: the bin holding 0 strictly inside it, set to exactly 0 when sampled
  // (SPEC 1.3), or kNoZeroBin.
  std::vector<std::uint32_t> zero_bin;
  std::vector<double> resample_rates;  // per initial variable, per second
  // Per transition variable from initial.size() on: the initial variable X(t) that X(t+1)
  // advances (SPEC 1.1, temporal map).
  std::vector<std::uint32_t> advances;

  static constexpr std::uint32_t kNoZeroBin = UINT32_MAX;
  bool categorical(std::uint32_t v) const { return edges[v].empty(); }
  // The initial variable labelled `label`; throws std::invalid_argument naming it otherwise.
  std::uint32_t variable(std::string_view label) const;
};

// `source` names the text in errors. Throws std::runtime_error "SOURCE: section S, line L, token
// T \"TEXT\": what is wrong" (or the part of it that applies) for anything that does not fit:
// unknown, repeated or missing sections, tokens that are not numbers of the right kind, counts
// of numbers that do not match the bins and parents, a cyclic graph, edges that do not ascend.
Model parse_model(std::string_view text, const std::string& source);
Model load_model(const std::filesystem::path& path);

// The bundled cor_v1.txt (data/encounter-models/, BSD-2-Clause, see NOTICE.md there) in the
// source tree this toolchain was built from.
std::filesystem::path default_model_path();

}  // namespace acas::offline::llcem
