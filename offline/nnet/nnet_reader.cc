#include "offline/nnet/nnet_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace acas::offline {
namespace {

// Built by appending: GCC 12 at -O3 misreports -Wrestrict on "literal" + std::string (bug 105329).
std::string quoted(std::string_view text) {
  std::string out = "'";
  out += text;
  out += "'";
  return out;
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) {
    return {};
  }
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

// Walks the file line by line, keeping the line number for every message.
class NnetLines {
 public:
  NnetLines(std::istream& in, const std::string& source) : in_(in), source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(source_ + ":" + std::to_string(line_number_) + ": " + what);
  }

  // Skips the leading "//" comment lines (and blank lines anywhere).
  // Returns the comma separated fields of the next line; `what` describes the expected content.
  std::vector<std::string_view> next(const std::string& what) {
    while (true) {
      if (!std::getline(in_, line_)) {
        if (in_.bad()) {
          fail("read error while expecting " + what);
        }
        ++line_number_;
        fail("file ends here; expected " + what + " (the file is truncated)");
      }
      ++line_number_;
      const std::string_view content = trim(line_);
      if (content.empty()) {
        continue;
      }
      if (content.starts_with("//")) {
        if (in_header_) {
          continue;
        }
        fail("comment line after the header; expected " + what);
      }
      in_header_ = false;
      return split(content);
    }
  }

  // After the last bias only blank lines may follow.
  void expect_end() {
    while (std::getline(in_, line_)) {
      ++line_number_;
      if (!trim(line_).empty()) {
        fail(
            "unexpected content after the last bias of the output layer; the layer sizes "
            "declare fewer values than the file holds");
      }
    }
  }

  // The fields of the next line, which must number exactly `count`.
  std::vector<std::string_view> fields(std::size_t count, const std::string& what) {
    std::vector<std::string_view> f = next(what);
    if (f.size() != count) {
      fail("expected " + what + ": " + std::to_string(count) + " comma separated value" +
           (count == 1 ? "" : "s") + ", found " + std::to_string(f.size()));
    }
    return f;
  }

  long long integer(std::string_view field, const std::string& what, long long min,
                    long long max) const {
    long long value = 0;
    const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (ec == std::errc::result_out_of_range) {
      fail(what + " '" + std::string(field) + "' is absurdly large, expected a value in [" +
           std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    if (ec != std::errc() || end != field.data() + field.size()) {
      fail("'" + std::string(field) + "' is not an integer; expected " + what);
    }
    if (value < min || value > max) {
      fail(what + " is " + std::to_string(value) + ", expected a value in [" + std::to_string(min) +
           ", " + std::to_string(max) + "]");
    }
    return value;
  }

  float number(std::string_view field, const std::string& what) const {
    double value = 0.0;
    const char* begin = field.data();
    if (!field.empty() && field.front() == '+') {
      ++begin;  // from_chars rejects a leading '+', some writers emit one
    }
    const auto [end, ec] = std::from_chars(begin, field.data() + field.size(), value);
    if (ec != std::errc() || end != field.data() + field.size() || begin == end) {
      fail(quoted(field) + " is not a number; expected " + what);
    }
    if (!std::isfinite(value) || std::abs(value) > std::numeric_limits<float>::max()) {
      fail(quoted(field) + " is not a finite float32; expected " + what);
    }
    return static_cast<float>(value);
  }

  Eigen::VectorXf numbers(std::size_t count, const std::string& what) {
    const std::vector<std::string_view> f = fields(count, what);
    Eigen::VectorXf v(static_cast<Eigen::Index>(count));
    for (std::size_t i = 0; i < count; ++i) {
      v[static_cast<Eigen::Index>(i)] = number(f[i], what);
    }
    return v;
  }

 private:
  // Comma separated, the final comma optional; an empty field elsewhere is an error.
  std::vector<std::string_view> split(std::string_view content) const {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    while (start <= content.size()) {
      const std::size_t comma = content.find(',', start);
      const std::size_t stop = comma == std::string_view::npos ? content.size() : comma;
      const std::string_view field = trim(content.substr(start, stop - start));
      const bool last = comma == std::string_view::npos;
      if (field.empty()) {
        if (last && !out.empty()) {
          break;  // trailing comma
        }
        fail("empty value between commas (value " + std::to_string(out.size() + 1) + ")");
      }
      out.push_back(field);
      if (last) {
        break;
      }
      start = comma + 1;
    }
    return out;
  }

  std::istream& in_;
  const std::string& source_;
  std::string line_;
  std::size_t line_number_ = 0;
  bool in_header_ = true;
};

}  // namespace

FloatMlp read_nnet(std::istream& stream, const std::string& source) {
  NnetLines lines(stream, source);

  const auto counts = lines.fields(4, "numLayers,inputSize,outputSize,maxLayerSize");
  const long long num_layers = lines.integer(counts[0], "numLayers", 1, kMaxNnetLayers);
  const long long input_size = lines.integer(counts[1], "inputSize", 1, kMaxNnetWidth);
  const long long output_size = lines.integer(counts[2], "outputSize", 1, kMaxNnetWidth);
  const long long max_size = lines.integer(counts[3], "maxLayerSize", 1, kMaxNnetWidth);

  const auto size_fields = lines.fields(
      static_cast<std::size_t>(num_layers + 1),
      "the layer sizes (numLayers + 1 = " + std::to_string(num_layers + 1) + " values)");
  std::vector<Eigen::Index> sizes;
  for (std::size_t i = 0; i < size_fields.size(); ++i) {
    sizes.push_back(static_cast<Eigen::Index>(
        lines.integer(size_fields[i], "layer size " + std::to_string(i), 1, kMaxNnetWidth)));
  }
  if (sizes.front() != input_size || sizes.back() != output_size ||
      *std::max_element(sizes.begin(), sizes.end()) != max_size) {
    lines.fail(
        "layer sizes disagree with the counts line: expected the first size to be "
        "inputSize (" +
        std::to_string(input_size) + "), the last outputSize (" + std::to_string(output_size) +
        ") and the largest maxLayerSize (" + std::to_string(max_size) + ")");
  }

  lines.fields(1, "the legacy flag (one value, e.g. 0)");
  const auto in = static_cast<std::size_t>(input_size);
  InputNormalization norm;
  norm.lo = lines.numbers(in, "input minimums (inputSize values)");
  norm.hi = lines.numbers(in, "input maximums (inputSize values)");
  if ((norm.lo.array() > norm.hi.array()).any()) {
    lines.fail("an input maximum is below its minimum");
  }
  const Eigen::VectorXf means =
      lines.numbers(in + 1, "means (inputSize values, then one output mean)");
  norm.mean = means.head(input_size);
  const Eigen::VectorXf ranges =
      lines.numbers(in + 1, "ranges (inputSize values, then one output range)");
  norm.range = ranges.head(input_size);
  if ((norm.range.array() <= 0.0F).any()) {
    lines.fail("an input range is not positive; expected ranges > 0");
  }
  OutputAffine affine{Eigen::VectorXf::Constant(output_size, ranges[input_size]),
                      Eigen::VectorXf::Constant(output_size, means[input_size])};

  std::vector<DenseLayer> layers;
  for (std::size_t l = 0; l + 1 < sizes.size(); ++l) {
    const Eigen::Index cols = sizes[l];
    const Eigen::Index rows = sizes[l + 1];
    DenseLayer layer{Eigen::MatrixXf(rows, cols), Eigen::VectorXf(rows)};
    for (Eigen::Index o = 0; o < rows; ++o) {
      layer.weights.row(o) =
          lines
              .numbers(static_cast<std::size_t>(cols),
                       "weights of layer " + std::to_string(l) + ", neuron " + std::to_string(o) +
                           " (" + std::to_string(cols) + " values, one per input neuron)")
              .transpose();
    }
    for (Eigen::Index o = 0; o < rows; ++o) {
      layer.bias[o] = lines.numbers(1, "bias of layer " + std::to_string(l) + ", neuron " +
                                           std::to_string(o) + " (one value per line)")[0];
    }
    layers.push_back(std::move(layer));
  }
  lines.expect_end();
  try {
    return FloatMlp(std::move(layers), std::move(norm), std::move(affine), mlp::OutputRule::kArgMin,
                    0);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(source + ": " + e.what());
  }
}

FloatMlp read_nnet(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) {
    throw std::runtime_error(path.string() + ": cannot open the NNet file; check the path");
  }
  return read_nnet(file, path.string());
}

}  // namespace acas::offline
