# Shared by the end-to-end host checks (tests/emulator/*_check.sh), bash.
# shellcheck shell=bash
out=${FCE_OUT:?FCE_OUT is not set (run through fce_test.sh)}
check=$(basename "$0" .sh)

fail() {
  echo "${check}: $*" >&2
  exit 1
}

# same_trace GOLDEN BOARD: byte for byte, or the first cycle that differs, both ways.
same_trace() {
  [ -f "$2" ] || fail "the board wrote no $2"
  cmp -s "$1" "$2" && return 0
  local differ line
  differ=$(cmp "$1" "$2" 2>&1 || true)
  line=$(echo "${differ}" | sed -n 's/.* differ: .* line \([0-9]*\)$/\1/p')
  if [ -z "${line}" ]; then
    fail "$2 and $1 differ in length: $(wc -l <"$2") against $(wc -l <"$1") lines (encounter,t,action,advisory)"
  fi
  fail "the first differing cycle, line ${line} (encounter,t,action,advisory): board '$(sed -n "${line}p" "$2")', x86 evaluator '$(sed -n "${line}p" "$1")'"
}

# metrics_block JSON: the "metrics" object of an `acas eval --json` or `acas stream --report`
# file, as both write it (nlohmann dump(2), keys sorted), so that the two compare as text.
metrics_block() {
  sed -n '/^  "metrics": {$/,/^  },\{0,1\}$/p' "$1"
}

# kernel_is NAME [REPORT]: the flight computer's STATUS in the stream report (default
# report.json) names that kernel.
kernel_is() {
  local report=${out}/${2:-report.json}
  grep -q "\"kernel\": \"$1\"" "${report}" ||
    fail "the flight computer did not run the $1 kernel: $(grep '"kernel"' "${report}")"
}

# complete_report [REPORT]: every encounter flown with every advisory (default report.json).
complete_report() {
  local report=${out}/${1:-report.json}
  grep -q '"complete": true' "${report}" ||
    fail "the streamer's report is not complete (every encounter flown with every advisory): ${report}"
}
