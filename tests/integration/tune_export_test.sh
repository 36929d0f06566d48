#!/usr/bin/env bash
# `acas export --study` and `acas tune report` on a tiny study (2 trials of 2 seeds, a 2 x 16
# network, 200 encounters): a passing export writes a blob that `acas blob verify` arms, whose
# manifest carries the provenance, and whose int8 metrics are the ones the study recorded; a
# failed gate writes nothing, names the gate, exits non-zero and leaves an existing output as it
# was; a trial that does not exist, a model changed after its run and a file that is not a study
# are one line each. The report prints the three tables and, where `acas` draws plots, writes
# PNGs. Usage: tune_export_test.sh ACAS_BINARY HAVE_PLOTS(0|1)
set -euo pipefail
acas=$1
have_plots=${2:-0}
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail() { echo "tune_export_test: $*" >&2; exit 1; }

# The tiny training run every tuning test trains (seconds each).
cp "$(dirname "$0")/../data/tune/train-tiny.json" "${work}/train.json"
cat > "${work}/tune.json" <<'JSON'
{
  "seed": 5, "training": "train.json",
  "initial_design": 2, "trials": 2, "concurrency": 2, "seeds_per_trial": 2,
  "evaluation": {"generate": {"count": 200, "nominal_nmac_fraction": 0.5, "seed": 7},
                 "calibration_encounters": 40},
  "gates": {"max_p_nmac": 1, "max_risk_ratio": 1000, "max_p_alert": 1, "min_action_agreement": 0.5, "require_stable": false},
  "executor": {"kind": "local", "threads_per_task": 1, "local": {"processes": 2}}
}
JSON
study="${work}/s.db"
"${acas}" keygen -o "${work}/signer" > /dev/null
"${acas}" tune run --config "${work}/tune.json" --study "${study}" > "${work}/run.log" 2>&1 ||
  { cat "${work}/run.log" >&2; fail "the study failed"; }
sha_study=$(sha256sum "${study}")

expect_error() {  # PATTERN COMMAND...: fails unless COMMAND fails with one line matching PATTERN
  local pattern=$1
  shift
  if "$@" > "${work}/out" 2> "${work}/err"; then fail "accepted: $*"; fi
  grep -q -- "${pattern}" "${work}/err" || fail "unexpected message for $*: $(cat "${work}/err")"
  [ "$(wc -l < "${work}/err")" -eq 1 ] || fail "more than one line for $*: $(cat "${work}/err")"
}

# 1. A passing export: gates printed, blob armed, provenance in the manifest.
"${acas}" export --study "${study}" --trial 1 --key "${work}/signer.key" -o "${work}/t1.blob" \
  > "${work}/export.log" 2>&1 || { cat "${work}/export.log" >&2; fail "export of trial 1 failed"; }
for gate in max_p_nmac max_risk_ratio max_p_alert min_action_agreement; do
  grep -q "^${gate} .*PASS" "${work}/export.log" || { cat "${work}/export.log" >&2; fail "gate ${gate} not reported as PASS"; }
done
grep -q "the same as the study recorded" "${work}/export.log" ||
  { cat "${work}/export.log" >&2; fail "the blob's int8 metrics differ from the study's"; }
"${acas}" blob verify "${work}/t1.blob" --pubkey "${work}/signer.pub" > /dev/null ||
  fail "the exported blob is not armed"
"${acas}" blob inspect "${work}/t1.blob" > "${work}/inspect"
for field in '"provenance"' '"config_sha256"' '"chosen_seed"' '"seeds"' '"reward"' \
  '"int8_evaluation"' '"ci95"' '"gates"' '"git_commit"' '"created_utc"' '"result": "PASS"'; do
  grep -q -- "${field}" "${work}/inspect" || fail "manifest lacks ${field}"
done
# Provenance names files relative to where the command ran, never by this machine's absolute path.
grep -q "\"path\": \"$(realpath --relative-to="${PWD}" "${study}")\"" "${work}/inspect" ||
  fail "manifest lacks the study path relative to the working directory"
grep -q "\"${work}" "${work}/inspect" && fail "manifest records an absolute path: $(grep "\"${work}" "${work}/inspect")"
grep -q '"command": "acas export --study' "${work}/inspect" || fail "manifest lacks the command line"

# 2. A gate that cannot pass: nothing written, an existing output untouched.
echo "previous blob" > "${work}/t2.blob"
sha_before=$(sha256sum "${work}/t2.blob")
expect_error "certification failed, gate(s) max_p_" \
  "${acas}" export --study "${study}" --trial 1 --key "${work}/signer.key" -o "${work}/t2.blob" \
  --gate max_p_nmac=0 --gate max_p_alert=0
grep -q "^max_p_.*FAIL" "${work}/out" || fail "the gate table does not show the failure"
[ "${sha_before}" = "$(sha256sum "${work}/t2.blob")" ] || fail "a failed export changed the output"
ls "${work}" | grep -q 't2.blob.tmp' && fail "a failed export left a temporary file"
expect_error "no gate 'max_p_foo'" \
  "${acas}" export --study "${study}" --trial 1 --key "${work}/signer.key" -o "${work}/t2.blob" \
  --gate max_p_foo=1

# 3. Bad input: one line each, the study unchanged.
expect_error "no trial 99" \
  "${acas}" export --study "${study}" --trial 99 --key "${work}/signer.key" -o "${work}/t3.blob"
expect_error "no seed index 5" \
  "${acas}" export --study "${study}" --trial 1 --seed-index 5 --key "${work}/signer.key" -o "${work}/t3.blob"
echo "not a study" > "${work}/x.db"
expect_error "x.db" "${acas}" export --study "${work}/x.db" --trial 1 --key "${work}/signer.key" -o "${work}/t3.blob"
[ ! -e "${work}/t3.blob" ] || fail "a refused export wrote a blob"

# 4. The report: tables, and the plots where they are built.
"${acas}" tune report --study "${study}" --top 5 --plots "${work}/plots" > "${work}/report" 2>&1 ||
  { cat "${work}/report" >&2; fail "report failed"; }
for title in "Top 2 trials by value" "Their reward parameters" "P(Alert) of each seed"; do
  grep -q "${title}" "${work}/report" || { cat "${work}/report" >&2; fail "report lacks '${title}'"; }
done
grep -q "^rank *trial *origin *seed *P(NMAC) \[95% CI\] *P(Alert) *P(Reversal) *risk ratio \[95% CI\] *value" "${work}/report" ||
  fail "report lacks the metrics header"
if [ "${have_plots}" = 1 ]; then
  for png in objective metrics surrogate-alert surrogate-reversal surrogate-cease_alert; do
    f="${work}/plots/${png}.png"
    [ -f "${f}" ] || fail "report wrote no ${png}.png"
    [ "$(head -c 4 "${f}" | od -An -tx1 | tr -d ' ')" = 89504e47 ] || fail "${png}.png is not a PNG"
    [ "$(stat -c %s "${f}")" -gt 10000 ] || fail "${png}.png is only $(stat -c %s "${f}") bytes"
  done
fi

# 5. A model changed after its run is refused (last: it alters the study's directory).
[ "${sha_study}" = "$(sha256sum "${study}")" ] || fail "export or report changed the study file"
for model in "${study}".runs/trial-0001/seed-*/train/model.fmlp; do printf 'x' >> "${model}"; done
expect_error "SHA-256" \
  "${acas}" export --study "${study}" --trial 1 --key "${work}/signer.key" -o "${work}/t3.blob"
echo "tune_export_test: export certified and armed, provenance recorded; failed gates, bad input and a changed model refused; report tables$([ "${have_plots}" = 1 ] && echo " and $(ls "${work}/plots" | wc -l) plots")"
