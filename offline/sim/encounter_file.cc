#include "offline/sim/encounter_file.h"

#include <cstring>
#include <stdexcept>

#include "offline/common/atomic_file.h"
#include "offline/common/byte_io.h"
#include "offline/model/float_model_file.h"

namespace acas::offline {

namespace {

constexpr std::size_t kHeaderBytes = 48;
constexpr std::uint32_t kMaxMetadataBytes = 1U << 20;
constexpr std::uint32_t kMaxSegments = 65535;
constexpr const char* kAdvice =
    " The file is damaged, truncated or not an encounter set: generate it again (acas "
    "encounters generate) or copy it again.";

void write_state(ByteWriter& w, const AircraftState& s) {
  w.f64(s.north_ft);
  w.f64(s.east_ft);
  w.f64(s.up_ft);
  w.f64(s.speed_ft_s);
  w.f64(s.track_rad);
  w.f64(s.vz_ft_s);
}

AircraftState read_state(ByteReader& r, const std::string& who) {
  AircraftState s;
  s.north_ft = r.f64(who + " north_ft");
  s.east_ft = r.f64(who + " east_ft");
  s.up_ft = r.f64(who + " up_ft");
  s.speed_ft_s = r.f64(who + " speed_ft_s");
  s.track_rad = r.f64(who + " track_rad");
  s.vz_ft_s = r.f64(who + " vz_ft_s");
  return s;
}

void write_segments(ByteWriter& w, const std::vector<CommandSegment>& segments) {
  for (const CommandSegment& s : segments) {
    w.u32(s.start_s);
    w.f32(s.turn_rate_deg_s);
    w.f32(s.target_vz_ft_s);
    w.f32(s.accel_ft_s2);
  }
}

std::vector<CommandSegment> read_segments(ByteReader& r, std::size_t n, const std::string& who) {
  std::vector<CommandSegment> segments(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string field = who + " command " + std::to_string(i);
    segments[i].start_s = r.u32();
    segments[i].turn_rate_deg_s = r.f32(field + " turn_rate_deg_s");
    segments[i].target_vz_ft_s = r.f32(field + " target_vz_ft_s");
    segments[i].accel_ft_s2 = r.f32(field + " accel_ft_s2");
  }
  return segments;
}

}  // namespace

const char* to_string(EncounterSource source) {
  switch (source) {
    case EncounterSource::kUniform:
      return "uniform";
    case EncounterSource::kLlcem:
      return "llcem";
  }
  return "unknown";
}

std::vector<std::byte> serialize_encounter_set(const EncounterSet& set) {
  const std::string metadata = set.metadata.dump();
  if (set.encounters.size() > UINT32_MAX || metadata.size() > kMaxMetadataBytes) {
    throw std::invalid_argument("encounter set too large for the file format");
  }
  ByteWriter w;
  w.bytes(kEncounterFileMagic, sizeof kEncounterFileMagic);
  w.u16(kEncounterFormatVersion);
  w.u16(static_cast<std::uint16_t>(set.source));
  w.u32(static_cast<std::uint32_t>(set.encounters.size()));
  w.u64(set.seed);
  w.u64(set.candidates);
  w.u64(set.nominal_nmac_candidates);
  w.u32(static_cast<std::uint32_t>(metadata.size()));
  w.u32(0);
  w.bytes(metadata.data(), metadata.size());
  for (std::size_t i = 0; i < set.encounters.size(); ++i) {
    const Encounter& e = set.encounters[i];
    try {
      validate_encounter(e);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument("encounter " + std::to_string(i) + ": " + error.what());
    }
    if (e.ownship_commands.size() > kMaxSegments || e.intruder_commands.size() > kMaxSegments) {
      throw std::invalid_argument("encounter " + std::to_string(i) + " has too many commands");
    }
    w.u64(e.id);
    w.u32(e.duration_s);
    w.u16(static_cast<std::uint16_t>(e.ownship_commands.size()));
    w.u16(static_cast<std::uint16_t>(e.intruder_commands.size()));
    w.u8(e.nominal_nmac ? 1 : 0);
    w.u8(0);
    w.u16(0);
    w.f64(e.weight);
    write_state(w, e.ownship);
    write_state(w, e.intruder);
    write_segments(w, e.ownship_commands);
    write_segments(w, e.intruder_commands);
  }
  w.u32(crc32c(w.data()));
  return std::move(w.data());
}

EncounterSet deserialize_encounter_set(std::span<const std::byte> bytes,
                                       const std::string& source) {
  ByteReader r(bytes, "encounter set '" + source + "'", kAdvice);
  if (bytes.size() < kHeaderBytes + 4 ||
      std::memcmp(bytes.data(), kEncounterFileMagic, sizeof kEncounterFileMagic) != 0) {
    r.fail("not an encounter set: it does not start with the magic \"ACASENCS\"", 0);
  }
  const std::size_t crc_at = bytes.size() - 4;
  ByteReader trailer(bytes.subspan(crc_at), "encounter set '" + source + "'", kAdvice);
  if (trailer.u32() != crc32c(bytes.first(crc_at))) {
    r.fail("CRC-32C mismatch: the contents do not match the checksum in the trailer", crc_at);
  }
  r.take(sizeof kEncounterFileMagic);
  const std::uint16_t version = r.u16();
  if (version != kEncounterFormatVersion) {
    r.fail("format version " + std::to_string(version) +
               " is not supported (this toolchain "
               "reads version " +
               std::to_string(kEncounterFormatVersion) + ")",
           8);
  }
  EncounterSet set;
  const std::uint16_t src = r.u16();
  if (src > static_cast<std::uint16_t>(EncounterSource::kLlcem)) {
    r.fail("unknown source " + std::to_string(src), 10);
  }
  set.source = static_cast<EncounterSource>(src);
  const std::uint32_t count = r.u32();
  set.seed = r.u64();
  set.candidates = r.u64();
  set.nominal_nmac_candidates = r.u64();
  const std::uint32_t metadata_bytes = r.u32();
  if (r.u32() != 0) {
    r.fail("reserved header field is not zero", 44);
  }
  if (metadata_bytes > kMaxMetadataBytes) {
    r.fail("metadata length " + std::to_string(metadata_bytes) + " is absurd", 40);
  }
  const std::size_t metadata_at = r.offset();
  const std::span<const std::byte> text = r.take(metadata_bytes);
  try {
    set.metadata = nlohmann::json::parse(reinterpret_cast<const char*>(text.data()),
                                         reinterpret_cast<const char*>(text.data()) + text.size());
  } catch (const nlohmann::json::exception& e) {
    r.fail(std::string("metadata is not valid JSON: ") + e.what(), metadata_at);
  }
  // Each record is at least 128 bytes; a count beyond what the file holds is corruption, and
  // must not become a huge allocation.
  if (count > (crc_at - r.offset()) / 128) {
    r.fail("header declares " + std::to_string(count) + " encounters, more than the file holds",
           12);
  }
  set.encounters.resize(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t at = r.offset();
    const std::string who = "encounter " + std::to_string(i);
    Encounter& e = set.encounters[i];
    e.id = r.u64();
    e.duration_s = r.u32();
    const std::uint16_t own_n = r.u16();
    const std::uint16_t intruder_n = r.u16();
    const std::uint8_t nominal = r.u8();
    if (nominal > 1 || r.u8() != 0 || r.u16() != 0) {
      r.fail(who + ": flag or reserved byte out of range", at + 16);
    }
    e.nominal_nmac = nominal == 1;
    e.weight = r.f64(who + " weight");
    e.ownship = read_state(r, who + " ownship");
    e.intruder = read_state(r, who + " intruder");
    e.ownship_commands = read_segments(r, own_n, who + " ownship");
    e.intruder_commands = read_segments(r, intruder_n, who + " intruder");
    try {
      validate_encounter(e);
    } catch (const std::invalid_argument& error) {
      r.fail(who + ": " + error.what(), at);
    }
  }
  if (r.offset() != crc_at) {
    r.fail(std::to_string(crc_at - r.offset()) + " bytes after the last encounter", r.offset());
  }
  return set;
}

void save_encounter_set(const EncounterSet& set, const std::filesystem::path& path) {
  write_file_atomically(path, serialize_encounter_set(set));
}

EncounterSet load_encounter_set(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = read_file(path);
  return deserialize_encounter_set({reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()},
                                   path.string());
}

}  // namespace acas::offline
