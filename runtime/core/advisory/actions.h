// The nine combined advisories (DESIGN.md, "Actions"): index = 3 * vertical + horizontal.
#pragma once

#include <cstdint>

namespace acas::advisory {

inline constexpr std::uint8_t kActionCount = 9;
inline constexpr std::uint8_t kClearOfConflict = 4;  // vertical CLEAR, horizontal CLEAR

enum class Vertical : std::uint8_t { kClimb = 0, kClear = 1, kDescend = 2 };
enum class Horizontal : std::uint8_t { kLeft = 0, kClear = 1, kRight = 2 };

constexpr Vertical vertical_of(std::uint8_t action) {
  return static_cast<Vertical>(action / 3);
}
constexpr Horizontal horizontal_of(std::uint8_t action) {
  return static_cast<Horizontal>(action % 3);
}
constexpr std::uint8_t combine(Vertical v, Horizontal h) {
  return static_cast<std::uint8_t>(3 * static_cast<unsigned>(v) + static_cast<unsigned>(h));
}

// Sense of an axis: +1 climb / right, -1 descend / left, 0 clear. Reversals compare senses.
constexpr std::int8_t vertical_sense(std::uint8_t action) {
  return static_cast<std::int8_t>(1 - static_cast<int>(action / 3));
}
constexpr std::int8_t horizontal_sense(std::uint8_t action) {
  return static_cast<std::int8_t>(static_cast<int>(action % 3) - 1);
}

const char* action_name(std::uint8_t action);  // "CLIMB-LEFT" ... "COC" ... "DESCEND-RIGHT"

}  // namespace acas::advisory
