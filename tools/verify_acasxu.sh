#!/usr/bin/env bash
# The full ACAS Xu property set: `acas verify` of every property of Katz et al. (2017) that applies
# to each NNet network given (default: the repository's two), under VNN-COMP 2021's per-instance
# timeout, one row per instance and the totals. Properties 1-4 apply to every network, 5 and 6 to
# 1_1, 7 to 1_9, 8 to 2_9, 9 to 3_3 and 10 to 4_5 (data/properties/acasxu/); the network is named
# by its file, ACASXU_run2a_<a>_<b>_batch_2000.nnet. Exits non-zero only when acas fails; an
# `unknown` is a row of the table. --blob int8|int16 verifies instead the integer network that
# flies: each network exported by `acas export` (10,000 uniform calibration inputs, a fresh key)
# at that precision, verified with `acas verify --pubkey` (offline/verify/integer_verifier.h).
# Usage: tools/verify_acasxu.sh [--acas BINARY] [--timeout SECONDS] [--blob int8|int16]
#        [NETWORK.nnet ...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
acas="${root}/build/release/tools/acas/acas"
timeout=116
blob=
while [[ $# -gt 0 ]]; do
  case $1 in
    --acas) acas=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --blob) blob=$2; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    -*) echo "verify_acasxu.sh: unknown option $1; see --help" >&2; exit 2 ;;
    *) break ;;
  esac
done
[[ -x "${acas}" ]] || { echo "verify_acasxu.sh: no acas at ${acas}; build it (cmake --build --preset release) or pass --acas" >&2; exit 2; }
nets=("$@")
if [[ ${#nets[@]} -eq 0 ]]; then
  nets=("${root}"/tests/data/nnet/ACASXU_run2a_*_batch_2000.nnet)
fi

applies() {  # NET PROPERTY -> whether Katz et al. pose the property for that network
  case $2 in
    1|2|3|4) return 0 ;;
    5|6) [[ $1 == 1_1 ]] ;;
    7) [[ $1 == 1_9 ]] ;;
    8) [[ $1 == 2_9 ]] ;;
    9) [[ $1 == 3_3 ]] ;;
    10) [[ $1 == 4_5 ]] ;;
  esac
}

[[ -z ${blob} || ${blob} == int8 || ${blob} == int16 ]] ||
  { echo "verify_acasxu.sh: --blob takes int8 or int16, not ${blob}" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
out="${work}/out.txt"
if [[ -n ${blob} ]]; then
  "${acas}" keygen -o "${work}/key" > /dev/null
fi
printf '%-6s %-9s %-9s %9s %10s\n' network property result seconds boxes
declare -A count=([holds]=0 [violated]=0 [unknown]=0)
total=0
for nnet in "${nets[@]}"; do
  name=$(basename "${nnet}")
  if [[ ! ${name} =~ ^ACASXU_run2a_([1-5]_[1-9])_batch_2000\.nnet$ ]]; then
    echo "verify_acasxu.sh: ${nnet}: not named ACASXU_run2a_<a>_<b>_batch_2000.nnet, so which properties apply is unknown" >&2
    exit 2
  fi
  net=${BASH_REMATCH[1]}
  model=("--model" "${nnet}")
  if [[ -n ${blob} ]]; then
    "${acas}" import-nnet "${nnet}" -o "${work}/${net}.fmlp" > /dev/null
    "${acas}" export --model "${work}/${net}.fmlp" --key "${work}/key.key" --precision "${blob}" \
      -o "${work}/${net}.blob" > /dev/null
    model=("--model" "${work}/${net}.blob" "--pubkey" "${work}/key.pub")
  fi
  for k in 1 2 3 4 5 6 7 8 9 10; do
    applies "${net}" "${k}" || continue
    "${acas}" verify "${model[@]}" --property "${root}/data/properties/acasxu/prop_${k}.vnnlib" \
      --timeout "${timeout}" > "${out}"
    result=$(tail -n 1 "${out}" | cut -d' ' -f1)
    seconds=$(grep -o 'in [0-9.]* s' "${out}" | tail -n 1 | cut -d' ' -f2)
    boxes=$(grep -o 'bounded [0-9]* boxes' "${out}" | cut -d' ' -f2)
    printf '%-6s %-9s %-9s %9.2f %10s\n' "${net}" "prop_${k}" "${result}" "${seconds}" "${boxes}"
    count[${result}]=$((count[${result}] + 1))
    total=$(awk -v a="${total}" -v b="${seconds}" 'BEGIN { printf "%.2f", a + b }')
  done
done
echo "holds ${count[holds]}, violated ${count[violated]}, unknown ${count[unknown]} (timeout ${timeout} s); ${total} s in all"
