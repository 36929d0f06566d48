// libFuzzer target: the encounter-set reader (schemas/encounters.md) on arbitrary bytes.
// std::runtime_error naming the problem is its documented refusal; any other exception, a
// crash, a sanitizer report or a hang is a bug.
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>

#include "offline/sim/encounter_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const acas::offline::EncounterSet set =
        acas::offline::deserialize_encounter_set(std::as_bytes(std::span(data, size)), "fuzz.enc");
    static_cast<void>(set);
  } catch (const std::runtime_error&) {
    // A refused file: expected.
  }
  return 0;
}
