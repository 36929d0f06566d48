#!/usr/bin/env bash
# Runs one emulator test (tests/emulator/CMakeLists.txt, acas_fce_test): boots the board with
# `tools/fce/fce.sh run ARGS... --out OUT_DIR`, then, if the guest script succeeded and a host
# command follows `--`, runs it with FCE_OUT=OUT_DIR to check what the board wrote.
# Usage: fce_test.sh OUT_DIR FCE_RUN_ARGS... [-- HOST_COMMAND...]
set -euo pipefail
out=$1
shift
run_args=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  run_args+=("$1")
  shift
done
[ $# -gt 0 ] && shift

# --live: the console goes to the test's output, which CTest shows when the test fails.
bash "$(dirname "$0")/../../tools/fce/fce.sh" run "${run_args[@]}" --out "${out}" --live
[ $# -eq 0 ] || FCE_OUT=${out} "$@"
