#!/usr/bin/env bash
# e2e_golden_current: the x86 golden results of the end-to-end fixture (tests/data/e2e) are what
# this build's evaluator gives for the committed blob and encounters, byte for byte, so that the
# emulator tests (tests/emulator, aarch64) compare with results that cannot go stale.
#   e2e_golden_test.sh ACAS FIXTURE_DIR            compare (the test)
#   e2e_golden_test.sh ACAS FIXTURE_DIR --update   rewrite the golden files in FIXTURE_DIR
set -euo pipefail
acas=$1
fixture=$2
update=${3:-}
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT

# eval_fixture BLOB ARGS...: the fixture's blob BLOB (policy or policy-lookahead) on its encounters.
eval_fixture() {
  local blob=$1
  shift
  "${acas}" eval --model "${fixture}/${blob}.blob" --pubkey "${fixture}/signer.pub" \
    --encounters "${fixture}/encounters.enc" --threads 1 "$@" >>"${work}/eval.txt" 2>&1 ||
    { cat "${work}/eval.txt" >&2; echo "e2e_golden: acas eval ${blob} $* failed" >&2; exit 1; }
}
# closed_loop BLOB PREFIX: the closed-loop trace and metrics object (as `acas eval --json` and
# `acas stream --report` both print it: tests/emulator/e2e_check_lib.sh, metrics_block).
closed_loop() {
  eval_fixture "$1" --trace "${work}/$2_trace.csv" --json "${work}/$2.json"
  sed -n '/^  "metrics": {$/,/^  },\{0,1\}$/p' "${work}/$2.json" >"${work}/$2_metrics.json"
}
eval_fixture policy --open-loop --trace "${work}/open_loop_trace.csv"
closed_loop policy closed_loop
closed_loop policy-lookahead closed_loop_lookahead

golden=(open_loop_trace.csv closed_loop_trace.csv closed_loop_metrics.json
  closed_loop_lookahead_trace.csv closed_loop_lookahead_metrics.json)
if [ "${update}" = --update ]; then
  for f in "${golden[@]}"; do cp "${work}/${f}" "${fixture}/${f}"; done
  echo "e2e_golden: wrote ${golden[*]} in ${fixture}"
  exit 0
fi
stale=0
for f in "${golden[@]}"; do
  if ! cmp -s "${fixture}/${f}" "${work}/${f}"; then
    echo "e2e_golden: ${fixture}/${f} is not what this build's acas eval gives:" >&2
    diff "${fixture}/${f}" "${work}/${f}" | head -n 10 | sed 's/^/  /' >&2 || true
    stale=1
  fi
done
if [ "${stale}" -ne 0 ]; then
  echo "e2e_golden: if the change is intended, regenerate them with a host build's acas:" >&2
  echo "  bash tests/integration/e2e_golden_test.sh build/dev/tools/acas/acas tests/data/e2e --update" >&2
  exit 1
fi
echo "e2e_golden: ${golden[*]} are current"
