#include "offline/verify/verdict.h"

namespace acas::offline::verify {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kHolds:
      return "holds";
    case Verdict::kViolated:
      return "violated";
    case Verdict::kUnknown:
      break;
  }
  return "unknown";
}

}  // namespace acas::offline::verify
