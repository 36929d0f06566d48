// Reader of the VNN-LIB subset that the ACAS Xu benchmarks use (VNN-COMP 2021 onwards):
//
//   (declare-const X_i Real) and (declare-const Y_j Real), numbered from 0 without gaps;
//   (assert F) where F is an atom, (and F ...) or (or F ...);
//   atoms (<= a b), (>= a b), (< a b), (> a b) over linear terms: a name, a number,
//   (+ t ...), (- t ...), (* number t);
//   over the inputs only bounds of one X_i each, possibly as an `or` of `and`s of bounds (a union
//   of boxes, ACAS Xu property 6); over the outputs any linear comparison, with `and` and `or`.
//
// The asserted formula is the negation of the property: a point that meets it is a
// counterexample. Everything else (another sort, a term that is not linear, a constraint that
// mixes X and Y, an input without both bounds, a command such as check-sat) is refused as
// "<file>:<line>: <what> ...; <what the subset supports>".
#pragma once

#include <filesystem>
#include <string>

#include "offline/verify/property.h"

namespace acas::offline::verify {

// Throws std::runtime_error with the one-line message above. With `region_only` the file states an
// input region alone, for a property whose outputs its reader fixes (acas verify --mirror): it
// declares no Y_j and asserts nothing over outputs; the Property has no unsafe conjunction.
Property parse_vnnlib(const std::string& text, const std::string& source, bool region_only = false);
Property read_vnnlib(const std::filesystem::path& path, bool region_only = false);

}  // namespace acas::offline::verify
