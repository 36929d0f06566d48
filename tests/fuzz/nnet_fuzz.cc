// libFuzzer target: the NNet text reader on arbitrary bytes. std::runtime_error is its documented
// way of refusing a file; any other exception, a crash, a sanitizer report or a hang is a bug.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "offline/nnet/nnet_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const acas::offline::FloatMlp mlp = acas::offline::read_nnet(in, "fuzz.nnet");
    static_cast<void>(mlp);
  } catch (const std::runtime_error&) {
    // A refused file: expected.
  }
  return 0;
}
