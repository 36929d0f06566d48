#!/usr/bin/env bash
# Static checks: clang-format over all project C++ (reports, changes nothing) and clang-tidy with
# runtime/.clang-tidy over the flight code. Usage: tools/lint.sh [BUILD_DIR] (a configured host
# build; its compile_commands.json drives clang-tidy). Exits non-zero on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/dev}
[ -f "${build}/compile_commands.json" ] || cmake --preset dev >/dev/null

# A check of nothing is a failure, not "clean": no git checkout, or a compilation database of
# another tree, would otherwise pass.
mapfile -t sources < <(git ls-files '*.h' '*.cc')
if [ "${#sources[@]}" -eq 0 ]; then
  echo "lint: git ls-files found no C++ file in $PWD; run it in a git checkout of the project" >&2
  exit 1
fi
# Only this architecture's kernels are in the compilation database.
present=()
while read -r f; do
  grep -q "\"file\": \"$PWD/$f\"" "${build}/compile_commands.json" && present+=("$f")
done < <(git ls-files 'runtime/*.cc')
if [ "${#present[@]}" -eq 0 ]; then
  echo "lint: ${build}/compile_commands.json lists no runtime/ file of $PWD; configure a host build of this tree (cmake --preset dev) and pass its directory" >&2
  exit 1
fi

clang-format --dry-run --Werror "${sources[@]}"
for f in "${present[@]}"; do
  clang-tidy -p "${build}" --quiet "$f" 2>/dev/null
done
echo "lint: clean (${#sources[@]} files formatted, ${#present[@]} runtime files tidy)"
