#!/usr/bin/env bash
# Host side of emulator_closed_loop: flown closed loop by acas-fc's advisories on the board, the
# fixture's encounters give the x86 evaluator's metrics (P(NMAC), P(Alert), P(Reversal), their
# counts and intervals) and, cycle for cycle, its advisories: with the fixture's blob, and with
# its look-ahead twin (two rows per intruder, runtime/core/lookahead), on the board as on x86.
# Usage: closed_loop_check.sh GOLDEN_DIR KERNEL
set -euo pipefail
. "$(dirname "$0")/e2e_check_lib.sh"

# closed_loop PREFIX: the board's PREFIX files against the golden closed_loop_PREFIX ones.
closed_loop() {
  local board_prefix=$1 golden_prefix=$2
  complete_report "${board_prefix}report.json"
  kernel_is "${kernel}" "${board_prefix}report.json"
  local board
  board=$(metrics_block "${out}/${board_prefix}report.json")
  [ -n "${board}" ] || fail "no metrics in ${out}/${board_prefix}report.json"
  if [ "${board}" != "$(cat "${golden}/${golden_prefix}metrics.json")" ]; then
    diff <(cat "${golden}/${golden_prefix}metrics.json") <(echo "${board}") | sed 's/^/  /' >&2 || true
    fail "the board's closed-loop metrics (>) are not the x86 evaluator's (<, ${golden}/${golden_prefix}metrics.json)"
  fi
  same_trace "${golden}/${golden_prefix}trace.csv" "${out}/${board_prefix}trace.csv"
  echo "${check}: ${golden_prefix%_}: metrics and $(($(wc -l <"${golden}/${golden_prefix}trace.csv") - 1)) closed-loop cycles equal the x86 evaluator's (kernel ${kernel})"
}

golden=$1
kernel=$2
closed_loop "" closed_loop_
closed_loop lookahead_ closed_loop_lookahead_
