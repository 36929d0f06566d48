// Encounter set files (schemas/encounters.md is the normative description): a set of encounters,
// fixed once generated, so that a set is shareable and every tool replays it bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "offline/sim/encounter.h"

namespace acas::offline {

inline constexpr char kEncounterFileMagic[8] = {'A', 'C', 'A', 'S', 'E', 'N', 'C', 'S'};
inline constexpr std::uint16_t kEncounterFormatVersion = 1;

enum class EncounterSource : std::uint16_t { kUniform = 0, kLlcem = 1 };
const char* to_string(EncounterSource source);

struct EncounterSet {
  EncounterSource source = EncounterSource::kUniform;
  std::uint64_t seed = 0;
  std::uint64_t candidates = 0;               // ids the generator drew to make the set
  std::uint64_t nominal_nmac_candidates = 0;  // of them, with a nominal NMAC
  // How it was made: generator and dynamics configs, toolchain version, time. Free-form JSON.
  nlohmann::json metadata = nlohmann::json::object();
  std::vector<Encounter> encounters;
};

std::vector<std::byte> serialize_encounter_set(const EncounterSet& set);
// `source` names the bytes in errors. Throws std::runtime_error naming the encounter index,
// the field and the byte offset of the first problem.
EncounterSet deserialize_encounter_set(std::span<const std::byte> bytes, const std::string& source);

void save_encounter_set(const EncounterSet& set, const std::filesystem::path& path);  // atomic
EncounterSet load_encounter_set(const std::filesystem::path& path);

}  // namespace acas::offline
