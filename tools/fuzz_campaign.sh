#!/usr/bin/env bash
# The fuzz campaign (tests/fuzz/README.md): builds the libFuzzer targets (the `fuzz` preset:
# clang, ASan + UBSan) and runs each for SECONDS (default 600), two at a time, keeping new inputs
# in build/fuzz/tests/fuzz/campaign/<target>/ and crashes as
# build/fuzz/tests/fuzz/campaign/<target>-crash-*. Prints one line per target: executions,
# executions per second, corpus size, coverage, and whether it found anything. Exits non-zero
# when a target crashed. Usage: tools/fuzz_campaign.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
# target:corpus (tests/fuzz/corpus/<corpus>)
all=(blob_fuzz:blob blob_resealed_fuzz:blob nnet_fuzz:nnet can_fc_fuzz:can_fc
     encounter_file_fuzz:encounters float_model_fuzz:fmlp config_json_fuzz:config
     candump_log_fuzz:candump)
selected=()
for entry in "${all[@]}"; do
  if [ "$#" -eq 0 ] || [[ " $* " == *" ${entry%%:*} "* ]]; then selected+=("${entry}"); fi
done
[ "${#selected[@]}" -gt 0 ] || { echo "fuzz_campaign: no such target: $*" >&2; exit 2; }

cmake --preset fuzz >/dev/null
targets=()
for entry in "${selected[@]}"; do targets+=("${entry%%:*}"); done
cmake --build --preset fuzz -j "$(nproc)" --target "${targets[@]}"

out=build/fuzz/tests/fuzz/campaign
mkdir -p "${out}"
run() {
  local target=${1%%:*} corpus=${1##*:}
  mkdir -p "${out}/${target}"
  "build/fuzz/tests/fuzz/${target}" -max_total_time="${seconds}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="${out}/${target}-" "${out}/${target}" \
    "tests/fuzz/corpus/${corpus}" > "${out}/${target}.log" 2>&1 || true
}
for ((i = 0; i < ${#selected[@]}; i += 2)); do
  run "${selected[i]}" &
  [ $((i + 1)) -lt ${#selected[@]} ] && run "${selected[i + 1]}" &
  wait
done

status=0
for entry in "${selected[@]}"; do
  target=${entry%%:*}
  log="${out}/${target}.log"
  stat() { sed -n "s/^stat::$1: *//p" "${log}"; }
  crashes=$(ls "${out}/${target}"-crash-* "${out}/${target}"-leak-* "${out}/${target}"-timeout-* 2>/dev/null | wc -l)
  cov=$(grep -o 'cov: [0-9]*' "${log}" | tail -1)
  printf '%-22s %10s executions, %6s/s, %s, corpus +%s, %s\n' "${target}" \
    "$(stat number_of_executed_units)" "$(stat average_exec_per_sec)" "${cov:-cov: ?}" \
    "$(stat new_units_added)" "$([ "${crashes}" -eq 0 ] && echo 'no findings' || echo "${crashes} FINDING(S)")"
  [ "${crashes}" -eq 0 ] || status=1
done
exit "${status}"
