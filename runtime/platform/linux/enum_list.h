// One list per enum: each of the platform's enums with printable names is written once, as an
// X-macro list of (enumerator, name) pairs in its header, and the enum class's enumerators, its
// count constant (where it has one) and its name table are all made from that list. A new
// enumerator therefore cannot lack its name, and a count cannot drift from the enum it counts.
//
//   #define ACAS_FRUITS(X) X(kApple, "apple") /* why a pear */ X(kPear, "pear")
//   enum class Fruit : std::uint8_t { ACAS_FRUITS(ACAS_ENUMERATOR) };
//   inline constexpr std::size_t kFruitCount = enum_count({ACAS_FRUITS(ACAS_ENUM_NAME)});
//   // and in the .cc:
//   constexpr std::array kFruitNames{ACAS_FRUITS(ACAS_ENUM_NAME)};
//   const char* to_string(Fruit f) { return enum_name(kFruitNames, f, "unknown fruit"); }
//
// A list spans lines joined by backslashes, so the comments inside it are /* */ ones: a // comment
// would swallow the rest of the list.
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>
#include <type_traits>

// The enumerator of a list entry, in list order from 0.
#define ACAS_ENUMERATOR(enumerator, name) enumerator,
// The printable name of a list entry: an element of the name table.
#define ACAS_ENUM_NAME(enumerator, name) name,

namespace acas::platform {

// The number of entries of a list, counted from its names: the enum's count constant.
constexpr std::size_t enum_count(std::initializer_list<const char*> names) {
  return names.size();
}

// The name of `value` in a table made by ACAS_ENUM_NAME, or `unknown` for a value past its end
// (one cast from an integer that names no enumerator).
template <typename Enum, std::size_t N>
constexpr const char* enum_name(const std::array<const char*, N>& names, Enum value,
                                const char* unknown) {
  static_assert(std::is_enum_v<Enum>);
  const auto index = static_cast<std::size_t>(value);
  return index < names.size() ? names[index] : unknown;
}

}  // namespace acas::platform
