#!/usr/bin/env bash
# Host side of emulator_closed_loop: flown closed loop by acas-fc's advisories on the board, the
# fixture's encounters give the x86 evaluator's metrics (P(NMAC), P(Alert), P(Reversal), their
# counts and intervals) and, cycle for cycle, its advisories.
# Usage: closed_loop_check.sh GOLDEN_TRACE GOLDEN_METRICS KERNEL
set -euo pipefail
. "$(dirname "$0")/e2e_check_lib.sh"
complete_report
kernel_is "$3"
board=$(metrics_block "${out}/report.json")
[ -n "${board}" ] || fail "no metrics in ${out}/report.json"
if [ "${board}" != "$(cat "$2")" ]; then
  diff <(cat "$2") <(echo "${board}") | sed 's/^/  /' >&2 || true
  fail "the board's closed-loop metrics (>) are not the x86 evaluator's (<, $2)"
fi
same_trace "$1" "${out}/trace.csv"
echo "${check}: metrics and $(($(wc -l <"$1") - 1)) closed-loop cycles equal the x86 evaluator's (kernel $3)"
