#!/usr/bin/env bash
# `acas verify` on the repository's two public ACAS Xu networks, with every property that applies
# to them and that the verifier decides within a minute here (offline/verify/README.md,
# "Status"), each under VNN-COMP 2021's per-instance timeout of 116 s. Every answer must be the
# known one (all of these hold, Katz et al. 2017 and VNN-COMP 2021), its last line the result
# word, and --json must carry it. Then a property that is violated: the COC cost above 0 ft in
# property 1's region, stated in physical units; its counterexample must lie in the region and,
# evaluated by the plain evaluator, meet it.
# Usage: verify_acasxu_test.sh ACAS_BINARY REPO_ROOT
set -euo pipefail
acas=$1
root=$2
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT

check() {
  local net=$1 property=$2 expected=$3 extra=${4:-}
  local nnet="${root}/tests/data/nnet/ACASXU_run2a_${net}_batch_2000.nnet"
  # shellcheck disable=SC2086
  "${acas}" verify --model "${nnet}" --property "${property}" --timeout 116 --json "${work}/r.json" \
    ${extra} > "${work}/out.txt"
  local last
  last=$(tail -n 1 "${work}/out.txt")
  if [[ "${last%% *}" != "${expected}" ]]; then
    echo "FAIL: net ${net}, $(basename "${property}"): expected ${expected}, got: ${last}" >&2
    cat "${work}/out.txt" >&2
    exit 1
  fi
  grep -q "\"result\": \"${expected}\"" "${work}/r.json"
  echo "net ${net} $(basename "${property}"): ${last} ($(grep -o 'in [0-9.]* s' "${work}/out.txt"))"
}

props="${root}/data/properties/acasxu"
for k in 1 2 3 4 5 6; do
  check 1_1 "${props}/prop_${k}.vnnlib" holds
done
for k in 1 3 4 9; do
  check 3_3 "${props}/prop_${k}.vnnlib" holds
done

cat > "${work}/coc-above-zero.vnnlib" <<'VNNLIB'
; Property 1's region in physical units; unsafe: a COC cost of at least 0 (a violated property).
(declare-const X_0 Real) (declare-const X_1 Real) (declare-const X_2 Real)
(declare-const X_3 Real) (declare-const X_4 Real)
(declare-const Y_0 Real) (declare-const Y_1 Real) (declare-const Y_2 Real)
(declare-const Y_3 Real) (declare-const Y_4 Real)
(assert (>= X_0 55947.691)) (assert (<= X_0 60760))
(assert (>= X_1 -3.141592)) (assert (<= X_1 3.141592))
(assert (>= X_2 -3.141592)) (assert (<= X_2 3.141592))
(assert (>= X_3 1145)) (assert (<= X_3 1200))
(assert (>= X_4 0)) (assert (<= X_4 60))
(assert (>= Y_0 0))
VNNLIB
check 1_1 "${work}/coc-above-zero.vnnlib" violated --physical
grep -q "counterexample, physical" "${work}/out.txt"
/usr/bin/python3 - "${work}/r.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
x = r["counterexample"]["physical_input"]
y = r["counterexample"]["reported_output"]
lo = [55947.691, -3.141592, -3.141592, 1145, 0]
hi = [60760, 3.141592, 3.141592, 1200, 60]
assert all(l - 1e-3 <= v <= h + 1e-3 for v, l, h in zip(x, lo, hi)), x
assert y[0] >= 0, y
PY
echo "verify_acasxu_test: all answers as known"
