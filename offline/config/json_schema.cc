#include "offline/config/json_schema.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

namespace acas::offline {
namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

// A $ref (or anyOf/oneOf) chain that goes this deep without descending into the document can
// only be a cycle in the schema; the bound keeps it from overflowing the stack.
constexpr int kMaxSchemaChain = 64;

constexpr std::array<std::string_view, 25> kKeywords = {"type",
                                                        "properties",
                                                        "required",
                                                        "additionalProperties",
                                                        "enum",
                                                        "const",
                                                        "minimum",
                                                        "maximum",
                                                        "exclusiveMinimum",
                                                        "exclusiveMaximum",
                                                        "minItems",
                                                        "maxItems",
                                                        "items",
                                                        "minLength",
                                                        "maxLength",
                                                        "$ref",
                                                        "$defs",
                                                        "oneOf",
                                                        "anyOf",
                                                        "default",
                                                        "description",
                                                        "title",
                                                        "$schema",
                                                        "$id",
                                                        "$comment"};

constexpr std::array<std::string_view, 7> kTypeNames = {"object",  "array",   "string", "number",
                                                        "integer", "boolean", "null"};

// Why a value failed: where, what is wrong and what to do. `type_mismatch` marks a value of the
// wrong type, which tells anyOf/oneOf which alternative the user was most likely writing.
struct Failure {
  std::string pointer;
  std::string what;
  std::string todo;
  bool type_mismatch = false;
};

// The message promises one line, whatever a key or a value in the document contains.
std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string pointer_token(std::string_view key) {
  std::string out;
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string child(const std::string& pointer, std::string_view key) {
  return pointer + "/" + pointer_token(key);
}
std::string child(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string as_json_string(std::string_view text) {
  return Json(std::string(text)).dump();
}

std::string join(const std::vector<std::string>& items, std::string_view separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    out += (i == 0 ? "" : std::string(separator)) + items[i];
  }
  return out;
}

// Short enough to keep the message readable, cut on a UTF-8 character boundary.
template <class J>
std::string show(const J& value) {
  std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  constexpr std::size_t kMax = 60;
  if (text.size() > kMax) {
    std::size_t cut = kMax - 3;
    while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) {
      --cut;
    }
    text = text.substr(0, cut) + "...";
  }
  return text;
}

// "got ..." part of a type error: scalars are shown, containers only named.
template <class J>
std::string describe(const J& value) {
  if (value.is_object()) {
    return "an object";
  }
  if (value.is_array()) {
    return "an array";
  }
  if (value.is_string()) {
    return "a string " + show(value);
  }
  return show(value);
}

std::string kind_of(const Json& value) {
  if (value.is_object()) {
    return "an object";
  }
  if (value.is_array()) {
    return "an array";
  }
  if (value.is_string()) {
    return "a string";
  }
  if (value.is_boolean()) {
    return "a boolean";
  }
  if (value.is_null()) {
    return "null";
  }
  return "a number";
}

std::string with_article(std::string_view type) {
  if (type == "null") {
    return "null";
  }
  const bool vowel = type == "object" || type == "array" || type == "integer";
  return std::string(vowel ? "an " : "a ") + std::string(type);
}

std::string type_phrase(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) {
      out += i + 1 == names.size() ? " or " : ", ";
    }
    out += with_article(names[i]);
  }
  return out;
}

// Optimal string alignment distance: an insertion, deletion, substitution or swap of neighbours
// costs one, which covers the usual typing slips.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) {
    d[i][0] = i;
  }
  for (std::size_t j = 0; j <= b.size(); ++j) {
    d[0][j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::optional<std::string> closest(std::string_view word, const std::vector<std::string>& options) {
  const std::size_t limit = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const std::string& option : options) {
    const std::size_t distance = edit_distance(word, option);
    if (distance < best_distance) {
      best_distance = distance;
      best = option;
    }
  }
  return best;
}

std::string did_you_mean(std::string_view word, const std::vector<std::string>& options,
                         std::string_view otherwise) {
  if (const auto suggestion = closest(word, options)) {
    return "did you mean " + as_json_string(*suggestion) + "?";
  }
  return std::string(otherwise);
}

template <class J>
bool is_integral(const J& value) {
  if (value.is_number_integer()) {
    return true;
  }
  if (!value.is_number_float()) {
    return false;
  }
  // Found by config_json_fuzz: 2.7e25 is a whole number, but no reader's integer holds it (a
  // conversion of it to std::size_t is undefined behaviour), so "integer" means one within 64 bits.
  const double d = value.template get<double>();
  constexpr double kTwoTo63 = 9223372036854775808.0;
  return std::isfinite(d) && std::trunc(d) == d && d >= -kTwoTo63 && d < 2.0 * kTwoTo63;
}

template <class J>
bool has_type(const J& value, std::string_view type) {
  if (type == "object") {
    return value.is_object();
  }
  if (type == "array") {
    return value.is_array();
  }
  if (type == "string") {
    return value.is_string();
  }
  if (type == "number") {
    return value.is_number();
  }
  if (type == "integer") {
    return is_integral(value);
  }
  if (type == "boolean") {
    return value.is_boolean();
  }
  return value.is_null();
}

// Exact for integers of either signedness, so that bounds near 2^63 compare correctly.
template <class J>
int compare_numbers(const J& a, const Json& b) {
  const auto three_way = [](auto x, auto y) {
    return std::cmp_less(x, y) ? -1 : (std::cmp_less(y, x) ? 1 : 0);
  };
  if (a.is_number_integer() && b.is_number_integer()) {
    if (a.is_number_unsigned()) {
      const auto x = a.template get<std::uint64_t>();
      return b.is_number_unsigned() ? three_way(x, b.get<std::uint64_t>())
                                    : three_way(x, b.get<std::int64_t>());
    }
    const auto x = a.template get<std::int64_t>();
    return b.is_number_unsigned() ? three_way(x, b.get<std::uint64_t>())
                                  : three_way(x, b.get<std::int64_t>());
  }
  const double x = a.template get<double>();
  const double y = b.get<double>();
  return x < y ? -1 : (y < x ? 1 : 0);
}

// JSON Schema counts a string's length in characters (code points), not bytes.
std::size_t code_points(const std::string& text) {
  return static_cast<std::size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
}

const Json& as_schema_value(const Json& value) {
  return value;
}
Json as_schema_value(const OrderedJson& value) {
  return Json(value);
}

std::string unescape_token(std::string_view token) {
  std::string out;
  for (std::size_t i = 0; i < token.size(); ++i) {
    if (token[i] == '~' && i + 1 < token.size() && (token[i + 1] == '0' || token[i + 1] == '1')) {
      out += token[i + 1] == '0' ? '~' : '/';
      ++i;
    } else {
      out += token[i];
    }
  }
  return out;
}

const Json* resolve_ref(const Json& root, std::string_view ref) {
  if (ref == "#") {
    return &root;
  }
  constexpr std::string_view kPrefix = "#/$defs/";
  if (!ref.starts_with(kPrefix) || ref.substr(kPrefix.size()).find('/') != std::string::npos) {
    return nullptr;
  }
  if (!root.is_object()) {
    return nullptr;
  }
  const auto defs = root.find("$defs");
  if (defs == root.end() || !defs->is_object()) {
    return nullptr;
  }
  const auto it = defs->find(unescape_token(ref.substr(kPrefix.size())));
  return it == defs->end() ? nullptr : &*it;
}

const Json* find_default(const Json& schema, const Json& root, int chain = 0) {
  if (!schema.is_object() || chain > kMaxSchemaChain) {
    return nullptr;
  }
  if (const auto it = schema.find("default"); it != schema.end()) {
    return &*it;
  }
  if (const auto ref = schema.find("$ref"); ref != schema.end() && ref->is_string()) {
    if (const Json* target = resolve_ref(root, ref->get<std::string>())) {
      return find_default(*target, root, chain + 1);
    }
  }
  return nullptr;
}

[[noreturn]] void schema_fail(const std::string& source, const std::string& where,
                              const std::string& what, const std::string& todo) {
  throw SchemaError(one_line(source + ": schema " + where + ": " + what + "; " + todo));
}

// More levels than any config has: a default whose schema gives its own members defaults of
// the same kind (node.next defaults to {} which is a node) would otherwise insert forever.
constexpr int kMaxInsertedDepth = 32;

// `inserted` is how deep inside an inserted default this is, -1 outside of one.
Json fill_defaults(Json document, const Json& schema, const Json& root, const std::string& source,
                   int chain = 0, int inserted = -1) {
  if (!schema.is_object() || chain > kMaxSchemaChain) {
    return document;
  }
  if (inserted > kMaxInsertedDepth) {
    schema_fail(source, "#", "defaults insert objects without end (a default recurs inside itself)",
                "break the cycle in the schema");
  }
  const int below = inserted < 0 ? -1 : inserted + 1;
  if (const auto ref = schema.find("$ref"); ref != schema.end() && ref->is_string()) {
    if (const Json* target = resolve_ref(root, ref->get<std::string>())) {
      document = fill_defaults(std::move(document), *target, root, source, chain + 1, inserted);
    }
  }
  if (document.is_object()) {
    const auto props = schema.find("properties");
    const bool has_props = props != schema.end() && props->is_object();
    if (has_props) {
      for (const auto& [name, sub] : props->items()) {
        if (document.contains(name)) {
          document[name] = fill_defaults(std::move(document[name]), sub, root, source, 0, below);
        } else if (const Json* value = find_default(sub, root)) {
          document[name] = fill_defaults(*value, sub, root, source, 0, inserted < 0 ? 0 : below);
        }
      }
    }
    const auto additional = schema.find("additionalProperties");
    if (additional != schema.end() && additional->is_object()) {
      for (auto& [name, value] : document.items()) {
        if (!has_props || !props->contains(name)) {
          value = fill_defaults(std::move(value), *additional, root, source, 0, below);
        }
      }
    }
  } else if (document.is_array()) {
    if (const auto items = schema.find("items"); items != schema.end()) {
      for (auto& element : document) {
        element = fill_defaults(std::move(element), *items, root, source, 0, below);
      }
    }
  }
  return document;
}

template <class Doc>
class Validator {
 public:
  Validator(const Json& root, const std::string& source) : root_(root), source_(source) {}

  // `chain` counts schemas entered without descending into the document ($ref, anyOf, oneOf).
  std::optional<Failure> check(const Doc& value, const Json& schema, const std::string& pointer,
                               int chain = 0) const {
    if (schema.is_boolean()) {
      if (schema.get<bool>()) {
        return std::nullopt;
      }
      return Failure{pointer, "no value is allowed here", "remove it"};
    }
    if (chain > kMaxSchemaChain) {
      schema_fail(source_, "#",
                  "$ref/anyOf/oneOf recurse without end at document " + shown(pointer),
                  "break the cycle in the schema");
    }
    if (const auto ref = schema.find("$ref"); ref != schema.end()) {
      if (auto failure =
              check(value, *resolve_ref(root_, ref->get<std::string>()), pointer, chain + 1)) {
        return failure;
      }
    }
    if (const auto type = schema.find("type"); type != schema.end()) {
      const auto names = type->is_string() ? std::vector<std::string>{type->get<std::string>()}
                                           : type->get<std::vector<std::string>>();
      if (std::none_of(names.begin(), names.end(),
                       [&](const std::string& name) { return has_type(value, name); })) {
        return type_failure(value, names, pointer);
      }
    }
    if (const auto expected = schema.find("const"); expected != schema.end()) {
      if (as_schema_value(value) != *expected) {
        return Failure{pointer, "expected " + show(*expected) + ", got " + show(value),
                       "write " + show(*expected),
                       kind_of(as_schema_value(value)) != kind_of(*expected)};
      }
    }
    if (const auto options = schema.find("enum"); options != schema.end()) {
      if (auto failure = check_enum(value, *options, pointer)) {
        return failure;
      }
    }
    if (value.is_number()) {
      if (auto failure = check_bounds(value, schema, pointer)) {
        return failure;
      }
    }
    if (value.is_string()) {
      if (auto failure = check_length(value.template get<std::string>(), schema, pointer)) {
        return failure;
      }
    }
    if (value.is_array()) {
      if (auto failure = check_item_count(value.size(), schema, pointer)) {
        return failure;
      }
    }
    if (const auto any_of = schema.find("anyOf"); any_of != schema.end()) {
      if (auto failure = check_alternatives(value, *any_of, pointer, chain, false)) {
        return failure;
      }
    }
    if (const auto one_of = schema.find("oneOf"); one_of != schema.end()) {
      if (auto failure = check_alternatives(value, *one_of, pointer, chain, true)) {
        return failure;
      }
    }
    if (value.is_array()) {
      if (const auto items = schema.find("items"); items != schema.end()) {
        for (std::size_t i = 0; i < value.size(); ++i) {
          if (auto failure = check(value[i], *items, child(pointer, i))) {
            return failure;
          }
        }
      }
    }
    if (value.is_object()) {
      return check_object(value, schema, pointer);
    }
    return std::nullopt;
  }

 private:
  static std::string shown(const std::string& pointer) { return pointer.empty() ? "/" : pointer; }

  static Failure type_failure(const Doc& value, const std::vector<std::string>& names,
                              const std::string& pointer) {
    const bool wants_number = std::find_if(names.begin(), names.end(), [](const std::string& n) {
                                return n == "number" || n == "integer";
                              }) != names.end();
    std::string todo = "write " + type_phrase(names) + " here";
    if (wants_number && value.is_string()) {
      const Json parsed = Json::parse(value.template get<std::string>(), nullptr, false);
      if (parsed.is_number()) {
        todo = "write the number without quotes";
      }
    } else if (value.is_number() && names.size() == 1 && names[0] == "integer") {
      todo = "use a whole number";
    }
    return Failure{pointer, "expected " + type_phrase(names) + ", got " + describe(value), todo,
                   true};
  }

  static std::optional<Failure> check_enum(const Doc& value, const Json& options,
                                           const std::string& pointer) {
    const auto& plain = as_schema_value(value);
    if (std::find(options.begin(), options.end(), plain) != options.end()) {
      return std::nullopt;
    }
    std::vector<std::string> shown_options;
    std::vector<std::string> strings;
    for (const Json& option : options) {
      shown_options.push_back(show(option));
      if (option.is_string()) {
        strings.push_back(option.get<std::string>());
      }
    }
    const std::string todo = value.is_string() ? did_you_mean(value.template get<std::string>(),
                                                              strings, "use one of them")
                                               : "use one of them";
    // A value of a type no option has is a type mismatch, for anyOf/oneOf's choice.
    const bool other_type = std::none_of(options.begin(), options.end(), [&](const Json& option) {
      return kind_of(option) == kind_of(plain);
    });
    return Failure{pointer, show(value) + " is not one of " + join(shown_options, ", "), todo,
                   other_type};
  }

  static std::optional<Failure> check_bounds(const Doc& value, const Json& schema,
                                             const std::string& pointer) {
    struct Bound {
      const char* keyword;
      bool (*violated)(int);
      const char* what;
      const char* todo;
    };
    static constexpr std::array<Bound, 4> kBounds = {{
        {"minimum", [](int c) { return c < 0; }, " is below the minimum ", "use a value >= "},
        {"exclusiveMinimum", [](int c) { return c <= 0; }, " is not above the exclusive minimum ",
         "use a value > "},
        {"maximum", [](int c) { return c > 0; }, " is above the maximum ", "use a value <= "},
        {"exclusiveMaximum", [](int c) { return c >= 0; }, " is not below the exclusive maximum ",
         "use a value < "},
    }};
    for (const Bound& bound : kBounds) {
      const auto limit = schema.find(bound.keyword);
      if (limit != schema.end() && bound.violated(compare_numbers(value, *limit))) {
        return Failure{pointer, show(value) + bound.what + show(*limit), bound.todo + show(*limit)};
      }
    }
    return std::nullopt;
  }

  static std::optional<Failure> check_length(const std::string& text, const Json& schema,
                                             const std::string& pointer) {
    const std::size_t length = code_points(text);
    const auto plural = [](std::size_t n) {
      return std::to_string(n) + (n == 1 ? " character" : " characters");
    };
    if (const auto min = schema.find("minLength");
        min != schema.end() && length < min->get<std::size_t>()) {
      return Failure{pointer,
                     as_json_string(text) + " has " + plural(length) + ", fewer than the minimum " +
                         std::to_string(min->get<std::size_t>()),
                     "lengthen it"};
    }
    if (const auto max = schema.find("maxLength");
        max != schema.end() && length > max->get<std::size_t>()) {
      return Failure{pointer,
                     "the string has " + plural(length) + ", more than the maximum " +
                         std::to_string(max->get<std::size_t>()),
                     "shorten it"};
    }
    return std::nullopt;
  }

  static std::optional<Failure> check_item_count(std::size_t count, const Json& schema,
                                                 const std::string& pointer) {
    const auto plural = [](std::size_t n) {
      return std::to_string(n) + (n == 1 ? " item" : " items");
    };
    if (const auto min = schema.find("minItems");
        min != schema.end() && count < min->get<std::size_t>()) {
      return Failure{pointer,
                     "the array has " + plural(count) + ", fewer than the minimum " +
                         std::to_string(min->get<std::size_t>()),
                     "add items"};
    }
    if (const auto max = schema.find("maxItems");
        max != schema.end() && count > max->get<std::size_t>()) {
      return Failure{pointer,
                     "the array has " + plural(count) + ", more than the maximum " +
                         std::to_string(max->get<std::size_t>()),
                     "remove items"};
    }
    return std::nullopt;
  }

  std::optional<Failure> check_alternatives(const Doc& value, const Json& alternatives,
                                            const std::string& pointer, int chain,
                                            bool exactly_one) const {
    std::vector<Failure> failures;
    std::vector<std::string> matched;
    for (std::size_t i = 0; i < alternatives.size(); ++i) {
      if (auto failure = check(value, alternatives[i], pointer, chain + 1)) {
        failures.push_back(std::move(*failure));
      } else if (!exactly_one) {
        return std::nullopt;
      } else {
        matched.push_back(std::to_string(i + 1));
      }
    }
    if (matched.size() == 1) {
      return std::nullopt;
    }
    if (matched.size() > 1) {
      return Failure{
          pointer,
          "matches alternatives " + join(matched, ", ") + " of oneOf, but exactly one must match",
          "make it fit only one of them"};
    }
    // The alternative whose type the value has is the one the user meant: its error is the
    // useful one. Only when that is ambiguous are all of them listed.
    std::vector<const Failure*> candidates;
    for (const Failure& failure : failures) {
      if (!(failure.type_mismatch && failure.pointer == pointer)) {
        candidates.push_back(&failure);
      }
    }
    if (candidates.size() == 1) {
      return *candidates.front();
    }
    std::vector<std::string> reasons;
    for (std::size_t i = 0; i < failures.size(); ++i) {
      const Failure& f = failures[i];
      reasons.push_back(std::to_string(i + 1) + ": " +
                        (f.pointer == pointer ? "" : shown(f.pointer) + " ") + f.what);
    }
    return Failure{pointer, "matches none of the alternatives (" + join(reasons, " | ") + ")",
                   "make it match one of them", candidates.empty()};
  }

  std::optional<Failure> check_object(const Doc& value, const Json& schema,
                                      const std::string& pointer) const {
    const auto props_it = schema.find("properties");
    const Json* props = props_it == schema.end() ? nullptr : &*props_it;
    const auto additional_it = schema.find("additionalProperties");
    const Json* additional = additional_it == schema.end() ? nullptr : &*additional_it;
    for (const auto& [key, member] : value.items()) {
      const std::string at = child(pointer, key);
      if (props != nullptr) {
        if (const auto sub = props->find(key); sub != props->end()) {
          if (auto failure = check(member, *sub, at)) {
            return failure;
          }
          continue;
        }
      }
      if (additional == nullptr) {
        continue;
      }
      if (additional->is_boolean() && !additional->get<bool>()) {
        std::vector<std::string> known;
        if (props != nullptr) {
          for (const auto& [name, sub] : props->items()) {
            known.push_back(name);
          }
        }
        if (known.empty()) {
          return Failure{at, "unknown key (this object takes no keys)", "remove it"};
        }
        return Failure{at, "unknown key (known keys: " + join(known, ", ") + ")",
                       did_you_mean(key, known, "remove it or use one of the known keys")};
      }
      if (auto failure = check(member, *additional, at)) {
        return failure;
      }
    }
    if (const auto required = schema.find("required"); required != schema.end()) {
      for (const Json& name_json : *required) {
        const auto name = name_json.get<std::string>();
        if (value.contains(name)) {
          continue;
        }
        std::string todo = "add it";
        if (props != nullptr) {
          if (const auto sub = props->find(name); sub != props->end() && sub->is_object()) {
            if (const auto d = sub->find("description"); d != sub->end()) {
              todo += " (" + d->get<std::string>() + ")";
            }
          }
        }
        return Failure{child(pointer, name), "required key is missing", todo};
      }
    }
    return std::nullopt;
  }

  const Json& root_;
  const std::string& source_;
};

// Checks the schema as a whole, before any document, so that a mistake in a branch that this
// document does not reach is still caught.
class SchemaChecker {
 public:
  SchemaChecker(const Json& root, const std::string& source) : root_(root), source_(source) {}

  void run() {
    check(root_, "#", true);
    // Only now: a default may use a $ref defined anywhere. A section's default is checked after
    // its own defaults are filled, as apply_defaults would leave it.
    const Validator<Json> validator(root_, source_);
    for (const auto& [schema, where] : defaults_) {
      const Json value = fill_defaults(schema->at("default"), *schema, root_, source_, 0, 0);
      if (auto failure = validator.check(value, *schema, "")) {
        schema_fail(source_, where + "/default",
                    "the default " + show(schema->at("default")) + " is invalid (" +
                        (failure->pointer.empty() ? "" : failure->pointer + ": ") + failure->what +
                        ")",
                    "fix the default or the constraints beside it");
      }
    }
  }

 private:
  void check(const Json& schema, const std::string& where, bool is_root) {
    if (schema.is_boolean()) {
      return;
    }
    if (!schema.is_object()) {
      schema_fail(source_, where, "a schema must be an object or a boolean, not " + kind_of(schema),
                  "fix the schema");
    }
    for (const auto& [key, value] : schema.items()) {
      check_keyword(schema, key, value, child(where, key), is_root);
    }
    const auto additional = schema.find("additionalProperties");
    const auto required = schema.find("required");
    if (additional != schema.end() && additional->is_boolean() && !additional->get<bool>() &&
        required != schema.end()) {
      const auto props = schema.find("properties");
      for (const Json& name : *required) {
        if (props == schema.end() || !props->contains(name.get<std::string>())) {
          schema_fail(source_, child(where, "required"),
                      as_json_string(name.get<std::string>()) +
                          " is required but additionalProperties is false and it is not in "
                          "properties, so no document can pass",
                      "add it to properties");
        }
      }
    }
  }

  void need(bool ok, const std::string& where, const std::string& what) {
    if (!ok) {
      schema_fail(source_, where, what, "fix the schema");
    }
  }

  void check_keyword(const Json& schema, const std::string& key, const Json& value,
                     const std::string& at, bool is_root) {
    if (key == "type") {
      const auto valid_name = [](const Json& name) {
        return name.is_string() && std::find(kTypeNames.begin(), kTypeNames.end(),
                                             name.get<std::string>()) != kTypeNames.end();
      };
      const bool ok = valid_name(value) || (value.is_array() && !value.empty() &&
                                            std::all_of(value.begin(), value.end(), valid_name));
      need(ok, at,
           "type must be one of object, array, string, number, integer, boolean, null, or a "
           "non-empty array of them, not " +
               show(value));
    } else if (key == "properties") {
      need(value.is_object(), at, "properties must be an object of schemas");
      for (const auto& [name, sub] : value.items()) {
        check(sub, child(at, name), false);
      }
    } else if (key == "required") {
      need(value.is_array(), at, "required must be an array of key names");
      std::set<std::string> seen;
      for (const Json& name : value) {
        need(name.is_string(), at, "required must be an array of key names");
        need(seen.insert(name.get<std::string>()).second, at,
             as_json_string(name.get<std::string>()) + " is listed twice");
      }
    } else if (key == "additionalProperties" || key == "items") {
      need(!value.is_array(), at,
           key + " must be a schema (the tuple form of items is prefixItems, not supported)");
      check(value, at, false);
    } else if (key == "enum") {
      need(value.is_array() && !value.empty(), at, "enum must be a non-empty array");
    } else if (key == "minimum" || key == "maximum" || key == "exclusiveMinimum" ||
               key == "exclusiveMaximum") {
      need(value.is_number(), at, key + " must be a number, not " + show(value));
    } else if (key == "minItems" || key == "maxItems" || key == "minLength" || key == "maxLength") {
      need(value.is_number_unsigned() ||
               (value.is_number_integer() && value.get<std::int64_t>() >= 0),
           at, key + " must be a non-negative integer, not " + show(value));
    } else if (key == "$ref") {
      need(value.is_string(), at, "$ref must be a string");
      if (resolve_ref(root_, value.get<std::string>()) == nullptr) {
        schema_fail(source_, at, "$ref " + show(value) + " does not resolve",
                    "refer to \"#\" or to \"#/$defs/NAME\" with NAME defined in the root's $defs");
      }
    } else if (key == "$defs") {
      if (!is_root) {
        schema_fail(source_, at,
                    "$defs is only supported at the root (a $ref names \"#/$defs/NAME\")",
                    "move it there");
      }
      need(value.is_object(), at, "$defs must be an object of schemas");
      for (const auto& [name, sub] : value.items()) {
        check(sub, child(at, name), false);
      }
    } else if (key == "oneOf" || key == "anyOf") {
      need(value.is_array() && !value.empty(), at, key + " must be a non-empty array of schemas");
      for (std::size_t i = 0; i < value.size(); ++i) {
        check(value[i], child(at, i), false);
      }
    } else if (key == "default") {
      defaults_.emplace_back(&schema, at.substr(0, at.size() - std::string("/default").size()));
    } else if (key == "const") {
      // Any JSON value.
    } else if (key == "description" || key == "title" || key == "$schema" || key == "$id" ||
               key == "$comment") {
      need(value.is_string(), at, key + " must be a string");
    } else {
      const std::vector<std::string> known(kKeywords.begin(), kKeywords.end());
      schema_fail(source_, at, "unsupported keyword " + as_json_string(key),
                  did_you_mean(key, known,
                               "remove it, or teach offline/config/json_schema.cc the keyword "
                               "(supported: " +
                                   join(known, ", ") + ")"));
    }
  }

  const Json& root_;
  const std::string& source_;
  std::vector<std::pair<const Json*, std::string>> defaults_;
};

template <class Doc>
void validate(const Doc& document, const Json& schema, const std::string& source) {
  SchemaChecker(schema, source).run();
  const Validator<Doc> validator(schema, source);
  if (auto failure = validator.check(document, schema, "")) {
    throw ConfigError(one_line(source + ": " + (failure->pointer.empty() ? "/" : failure->pointer) +
                               ": " + failure->what + "; " + failure->todo));
  }
}

// Parses as ordered_json so that errors come in the file's order. nlohmann keeps the last of two
// equal keys silently; a config that sets a value twice is a mistake, so it is an error here.
OrderedJson parse_config(const std::string& text, const std::string& source) {
  struct Frame {
    bool object;
    std::set<std::string> keys;
    std::string key;
    std::size_t index = 0;
  };
  std::vector<Frame> stack;
  const auto element_done = [&stack] {
    if (!stack.empty() && !stack.back().object) {
      ++stack.back().index;
    }
  };
  const OrderedJson::parser_callback_t on_event = [&](int, OrderedJson::parse_event_t event,
                                                      OrderedJson& parsed) {
    switch (event) {
      case OrderedJson::parse_event_t::object_start:
        stack.push_back(Frame{true, {}, {}, 0});
        break;
      case OrderedJson::parse_event_t::array_start:
        stack.push_back(Frame{false, {}, {}, 0});
        break;
      case OrderedJson::parse_event_t::key: {
        Frame& frame = stack.back();
        frame.key = parsed.get<std::string>();
        if (!frame.keys.insert(frame.key).second) {
          std::string pointer;
          for (const Frame& f : stack) {
            pointer = f.object ? child(pointer, f.key) : child(pointer, f.index);
          }
          throw ConfigError(one_line(source + ": " + pointer +
                                     ": key written twice in one object; keep one of them"));
        }
        break;
      }
      case OrderedJson::parse_event_t::value:
        element_done();
        break;
      case OrderedJson::parse_event_t::object_end:
      case OrderedJson::parse_event_t::array_end:
        stack.pop_back();
        element_done();
        break;
    }
    return true;
  };
  try {
    return OrderedJson::parse(text, on_event);
  } catch (const OrderedJson::parse_error& e) {
    // e.byte counts the characters read, the offending one included.
    const std::size_t offset = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    const auto line =
        1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n');
    const std::size_t newline = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
    const std::size_t column = newline == std::string::npos ? offset + 1 : offset - newline;
    // Drop nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 2: ".
    std::string detail = e.what();
    if (const auto at = detail.find("column "); at != std::string::npos) {
      if (const auto colon = detail.find(": ", at); colon != std::string::npos) {
        detail = detail.substr(colon + 2);
      }
    }
    throw ConfigError(one_line(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                               ": invalid JSON: " + detail + "; fix the syntax there"));
  } catch (const OrderedJson::out_of_range& e) {
    // Found by config_json_fuzz: a number beyond a double's range (406) escaped as nlohmann's own
    // exception. It carries no position; the number itself says where.
    std::string detail = e.what();
    if (const auto bracket = detail.find("] "); bracket != std::string::npos) {
      detail = detail.substr(bracket + 2);
    }
    throw ConfigError(one_line(source + ": invalid JSON: " + detail +
                               "; write a number within the range of a double (1.8e308)"));
  }
}

}  // namespace

void validate_json(const nlohmann::json& document, const nlohmann::json& schema,
                   const std::string& source) {
  validate(document, schema, source);
}

void validate_json(const nlohmann::ordered_json& document, const nlohmann::json& schema,
                   const std::string& source) {
  validate(document, schema, source);
}

nlohmann::json load_json_config(const std::filesystem::path& path, const nlohmann::json& schema) {
  const std::string source = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(one_line(source + ": cannot open: " + std::strerror(errno) +
                               "; check the path and its permissions"));
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw ConfigError(
        one_line(source + ": cannot read: " + std::strerror(errno) + "; check the file"));
  }
  return parse_json_config(text, schema, source);
}

nlohmann::json parse_json_config(std::string_view text, const nlohmann::json& schema,
                                 const std::string& source) {
  const OrderedJson document = parse_config(std::string(text), source);
  validate(document, schema, source);
  return Json(document);
}

nlohmann::json apply_defaults(const nlohmann::json& document, const nlohmann::json& schema) {
  return fill_defaults(document, schema, schema, "apply_defaults");
}

}  // namespace acas::offline
