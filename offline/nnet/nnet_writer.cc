#include "offline/nnet/nnet_writer.h"

#include <algorithm>
#include <charconv>
#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/nnet/nnet_reader.h"

namespace acas::offline {
namespace {

// The shortest decimal of the float widened to double: read_nnet() parses a double and narrows
// it, which gives back this float exactly (the float's shortest decimal could round twice).
void append_number(std::string& out, float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, static_cast<double>(value));
  out.append(buffer, result.ptr);
  out += ',';
}

void append_line(std::string& out, const Eigen::VectorXf& values) {
  for (const float v : values) {
    append_number(out, v);
  }
  out += '\n';
}

}  // namespace

std::string write_nnet(const FloatMlp& model) {
  const OutputAffine& affine = model.output();
  const float scale = affine.scale[0];
  const float offset = affine.offset[0];
  if ((affine.scale.array() != scale).any() || (affine.offset.array() != offset).any()) {
    throw std::invalid_argument(
        "the model's output scale and offset differ between outputs; the NNet format holds "
        "one output mean and range for all outputs");
  }
  std::vector<Eigen::Index> sizes{model.input_dim()};
  for (const DenseLayer& layer : model.layers()) {
    sizes.push_back(layer.weights.rows());
  }
  const Eigen::Index widest = *std::max_element(sizes.begin(), sizes.end());
  if (widest > kMaxNnetWidth) {
    throw std::invalid_argument("a layer is " + std::to_string(widest) +
                                " wide; NNet readers here accept up to " +
                                std::to_string(kMaxNnetWidth));
  }
  std::string out = "// Written by acas export-nnet. The advisory of this network is the " +
                    std::string(model.rule() == mlp::OutputRule::kArgMin ? "minimum" : "maximum") +
                    " output (NNet files do not record it; readers assume the minimum).\n";
  out += std::to_string(model.num_layers()) + "," + std::to_string(model.input_dim()) + "," +
         std::to_string(model.output_dim()) + "," + std::to_string(widest) + ",\n";
  for (const Eigen::Index size : sizes) {
    out += std::to_string(size) + ",";
  }
  out += "\n0,\n";
  const InputNormalization& norm = model.input();
  append_line(out, norm.lo);
  append_line(out, norm.hi);
  Eigen::VectorXf means(model.input_dim() + 1);
  means << norm.mean, offset;
  append_line(out, means);
  Eigen::VectorXf ranges(model.input_dim() + 1);
  ranges << norm.range, scale;
  append_line(out, ranges);
  for (const DenseLayer& layer : model.layers()) {
    for (Eigen::Index o = 0; o < layer.weights.rows(); ++o) {
      append_line(out, layer.weights.row(o).transpose());
    }
    for (const float b : layer.bias) {
      append_number(out, b);
      out += '\n';
    }
  }
  return out;
}

void save_nnet(const FloatMlp& model, const std::filesystem::path& path) {
  write_file_atomically(path, write_nnet(model));
}

}  // namespace acas::offline
