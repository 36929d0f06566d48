#!/usr/bin/env bash
# A study with `evaluation.lookahead_s` and the gate-aware proposer (schemas/tune.md), as
# configs/tune-campaign-lookahead.json runs: its three tiny runs (a 2 x 16 network, 200 encounters)
# fly their blobs with the horizon, the third trial is proposed under the gates as constraints;
# `acas export --study` seals the blob with the horizon, its header says so, and the metrics it
# certified are the study's and those `acas eval` of the blob gives; another --lookahead with
# --study is one line and writes nothing.
# Usage: tune_lookahead_test.sh ACAS_BINARY
set -euo pipefail
acas=$1
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail() { echo "tune_lookahead_test: $*" >&2; exit 1; }

cp "$(dirname "$0")/../data/tune/train-tiny.json" "${work}/train.json"
cat > "${work}/tune.json" <<'JSON'
{
  "seed": 5, "training": "train.json",
  "initial_design": 2, "trials": 3, "concurrency": 2, "seeds_per_trial": 1,
  "evaluation": {"generate": {"count": 200, "nominal_nmac_fraction": 0.5, "seed": 7},
                 "calibration_encounters": 40, "lookahead_s": 5},
  "proposer": {"constraints": "gates", "restarts": 2, "ei_candidates": 200},
  "gates": {"max_p_nmac": 1, "max_risk_ratio": 1000, "max_p_alert": 1, "min_action_agreement": 0.5, "require_stable": false},
  "executor": {"kind": "local", "threads_per_task": 1, "local": {"processes": 2}}
}
JSON
study="${work}/s.db"
"${acas}" keygen -o "${work}/signer" > /dev/null
"${acas}" tune run --config "${work}/tune.json" --study "${study}" > "${work}/run.log" 2>&1 ||
  { cat "${work}/run.log" >&2; fail "the study failed"; }
grep -q '"lookahead_s": 5' "${study}".runs/trial-0001/seed-0/task.json || fail "the task does not fly 5 s"
grep -q '^trial 3 (ei): proposed .*, P(gates hold) ' "${work}/run.log" ||
  { cat "${work}/run.log" >&2; fail "trial 3 was not proposed under the gates"; }

"${acas}" export --study "${study}" --trial 1 --key "${work}/signer.key" -o "${work}/t1.blob" \
  > "${work}/export.log" 2>&1 || { cat "${work}/export.log" >&2; fail "export of trial 1 failed"; }
grep -q "the same as the study recorded" "${work}/export.log" ||
  { cat "${work}/export.log" >&2; fail "the blob's metrics differ from the study's"; }
"${acas}" blob inspect "${work}/t1.blob" > "${work}/inspect"
grep -q '^look-ahead: *5 s$' "${work}/inspect" || fail "the blob's header does not say 5 s"

"${acas}" eval --model "${work}/t1.blob" --pubkey "${work}/signer.pub" \
  --encounters "${study}.runs/eval.enc" --json "${work}/eval.json" > "${work}/eval.log" 2>&1 ||
  fail "acas eval of the blob failed"
/usr/bin/python3 - "${work}/inspect" "${work}/eval.json" <<'PY' || fail "the certified metrics are not acas eval's"
import json, sys
text = open(sys.argv[1]).read()
manifest = json.loads(text[text.index("{"):text.rindex("(header read")])
certified = manifest["provenance"]["int8_evaluation"]["metrics"]
evaluated = json.load(open(sys.argv[2]))["metrics"]
sys.exit(0 if certified == evaluated else 1)
PY

if "${acas}" export --study "${study}" --trial 1 --key "${work}/signer.key" --lookahead 7 \
  -o "${work}/t7.blob" > /dev/null 2> "${work}/err"; then
  fail "a 5 s study's trial was sealed with 7 s"
fi
grep -q "evaluated with a look-ahead of 5 s, so --lookahead 7" "${work}/err" ||
  fail "the refusal does not say why: $(cat "${work}/err")"
[ "$(wc -l < "${work}/err")" -eq 1 ] || fail "more than one line: $(cat "${work}/err")"
[ ! -e "${work}/t7.blob" ] || fail "a refused export wrote a blob"
echo "tune_lookahead_test: a 5 s study's blob sealed and certified with 5 s, its metrics acas eval's"
