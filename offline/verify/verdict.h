// What a verifier answers, for every network form it verifies (float_verifier.h,
// integer_verifier.h): one verdict word, as VNN-COMP's result files give it, and its witness.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>

namespace acas::offline::verify {

enum class Verdict { kHolds, kViolated, kUnknown };
const char* to_string(Verdict v);

struct VerifyOptions {
  double timeout_seconds = 0.0;  // 0: no limit
  unsigned threads = 0;          // 0: one per core
};

struct VerifyResult {
  Verdict verdict = Verdict::kUnknown;
  std::string reason;  // why unknown
  // A violated property's witness in the property's units: its input, and the outputs the
  // network's plain evaluation gives there (FloatMlp for a float network, the runtime engine for
  // a blob).
  Eigen::VectorXf counterexample;
  Eigen::VectorXf outputs;
  std::size_t boxes = 0;  // boxes bounded
  double seconds = 0.0;
};

}  // namespace acas::offline::verify
