// Test helper for onnx_roundtrip_test.py: the raw outputs (before the output affine) that
// offline/model's FloatMlp computes for CSV rows, one row per line, with the digits that give
// back each float. `--normalized` takes the rows as normalized inputs, otherwise as physical ones.
#include <charconv>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "offline/common/csv_rows.h"
#include "offline/model/float_model_file.h"

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (argc == 4 && std::strcmp(argv[3], "--normalized") != 0)) {
    std::cerr << "usage: fmlp_eval MODEL.fmlp ROWS.csv [--normalized]\n";
    return 2;
  }
  try {
    const acas::offline::FloatMlp model = acas::offline::load_float_model(argv[1]);
    const acas::offline::CsvRows rows =
        acas::offline::read_csv_rows(argv[2], static_cast<std::size_t>(model.input_dim()));
    const Eigen::Map<const Eigen::MatrixXf> inputs(rows.values.data(), model.input_dim(),
                                                   static_cast<Eigen::Index>(rows.rows()));
    const Eigen::MatrixXf outputs =
        model.forward_normalized(argc == 4 ? Eigen::MatrixXf(inputs) : model.normalize(inputs));
    std::string out;
    for (Eigen::Index s = 0; s < outputs.cols(); ++s) {
      for (Eigen::Index o = 0; o < outputs.rows(); ++o) {
        char buffer[32];
        out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, outputs(o, s)).ptr);
        out += o + 1 < outputs.rows() ? ',' : '\n';
      }
    }
    std::cout << out;
  } catch (const std::exception& e) {
    std::cerr << "fmlp_eval: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
