#!/usr/bin/env bash
# Host side of emulator_open_loop: the advisories acas-fc sent over the board's vcan0 (NEON
# kernel, aarch64) equal, cycle for cycle, the x86 evaluator's for the same blob and encounters.
# Usage: open_loop_check.sh GOLDEN_TRACE KERNEL
set -euo pipefail
. "$(dirname "$0")/e2e_check_lib.sh"
complete_report
kernel_is "$2"
same_trace "$1" "${out}/trace.csv"
echo "${check}: $(($(wc -l <"$1") - 1)) cycles, every advisory the x86 evaluator's (kernel $2)"
