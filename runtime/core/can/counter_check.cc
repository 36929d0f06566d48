#include "runtime/core/can/counter_check.h"

namespace acas::can {

const char* to_string(CounterStatus status) {
  switch (status) {
    case CounterStatus::kOk:
      return "ok";
    case CounterStatus::kRepeated:
      return "counter repeated";
    case CounterStatus::kSkipped:
      return "counter skipped";
    case CounterStatus::kInvalid:
      return "counter over 4 bits";
  }
  return "unknown counter status";
}

}  // namespace acas::can
