#!/usr/bin/env bash
# include_rules_test: every #include "..." of the project's C++ obeys docs/DESIGN.md's arrows:
#   runtime/        includes neither offline/ nor tools/ nor tests/
#   runtime/core/   includes nothing of runtime/platform/
#   offline/        includes neither tools/ nor runtime/platform/ nor tests/
#   offline/optimize/ includes nothing of the rest of offline/ but offline/common/, nor runtime/:
#                   the optimizer knows nothing of studies, training or what it optimizes
#   tools/          includes nothing of tests/
# Usage: include_rules_test.sh SOURCE_DIR [FILE...]; with FILEs (paths relative to SOURCE_DIR, as
# the tree would hold them) only those are checked, which is how the test shows it catches a
# wrong include. Prints every violation as FILE:LINE: the include and the rule; fails on any.
set -euo pipefail
cd "$1"
shift
if [ "$#" -gt 0 ]; then
  files=("$@")
else
  mapfile -t files < <(git ls-files 'runtime/*.cc' 'runtime/*.h' 'offline/*.cc' 'offline/*.h' \
    'tools/*.cc' 'tools/*.h')
fi
[ "${#files[@]}" -gt 0 ] || { echo "include_rules_test: no file to check in $PWD" >&2; exit 1; }

forbidden() {  # FILE -> the include prefixes it may not use
  case "$1" in
    runtime/core/*) echo "offline/ tools/ tests/ runtime/platform/" ;;
    runtime/*) echo "offline/ tools/ tests/" ;;
    offline/optimize/*)
      echo "tools/ tests/ runtime/ $(cd offline && ls -d */ | grep -v -x -e optimize/ -e common/ |
        sed 's|^|offline/|' | tr '\n' ' ')" ;;
    offline/*) echo "tools/ tests/ runtime/platform/" ;;
    tools/*) echo "tests/" ;;
  esac
}

violations=0
for f in "${files[@]}"; do
  rules=$(forbidden "${f}")
  [ -n "${rules}" ] || continue
  while IFS=: read -r line include; do
    for prefix in ${rules}; do
      if [[ "${include}" == "${prefix}"* ]]; then
        room=${f%%/*}/
        [[ "${f}" == runtime/core/* ]] && room=runtime/core/
        [[ "${f}" == offline/optimize/* ]] && room=offline/optimize/
        echo "${f}:${line}: #include \"${include}\": ${room} may not include ${prefix}" >&2
        violations=$((violations + 1))
      fi
    done
  done < <(grep -n -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "${f}" |
           sed -E 's/^([0-9]+):[^"]*"([^"]*)".*/\1:\2/' || true)
done
if [ "${violations}" -gt 0 ]; then
  echo "include_rules_test: ${violations} include(s) against docs/DESIGN.md's arrows" >&2
  exit 1
fi
echo "include_rules_test: ${#files[@]} files, every include follows the arrows"
