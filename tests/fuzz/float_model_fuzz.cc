// libFuzzer target: the float model reader (schemas/float_model.md) on arbitrary bytes.
// std::runtime_error saying what is wrong is its documented refusal; anything else is a bug.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

#include "offline/model/float_model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const acas::offline::FloatMlp model =
        acas::offline::deserialize_float_model(std::as_bytes(std::span(data, size)), "fuzz.fmlp");
    static_cast<void>(model);
  } catch (const std::runtime_error&) {
    // A refused file: expected.
  }
  return 0;
}
