#!/usr/bin/env bash
# lint_refuses_zero_files: tools/lint.sh fails with one line saying why when its compilation
# database lists no runtime/ file, rather than printing "clean" for a check of nothing.
set -euo pipefail
lint=$1
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
echo '[]' > "${work}/compile_commands.json"
if bash "${lint}" "${work}" > "${work}/out" 2> "${work}/err"; then
  echo "lint_refuses_zero_files: lint passed with an empty compilation database: $(cat "${work}/out")" >&2
  exit 1
fi
grep -q "lists no runtime/ file" "${work}/err" ||
  { echo "lint_refuses_zero_files: unexpected message: $(cat "${work}/err")" >&2; exit 1; }
[ "$(wc -l < "${work}/err")" -eq 1 ] || { echo "lint_refuses_zero_files: more than one line" >&2; exit 1; }
grep -q clean "${work}/out" && { echo "lint_refuses_zero_files: lint said clean" >&2; exit 1; }
echo "lint_refuses_zero_files: refused with: $(cat "${work}/err")"
