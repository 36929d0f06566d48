#!/usr/bin/env bash
# One export recipe: `acas eval` of a float model flies the network that `acas export` seals from
# it. Evaluating the .fmlp (calibrated on the same encounters) and evaluating the exported blob as
# the flight computer loads it give the same metrics and the same advisory trace, cycle for
# cycle; the same with a look-ahead. Usage: export_recipe_test.sh ACAS_BINARY MODEL.fmlp
set -euo pipefail
acas=$1
model=$2
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT

"${acas}" keygen -o "${work}/signer" > /dev/null
"${acas}" encounters generate --count 400 --nominal-nmac-fraction 0.5 --seed 9100 \
  -o "${work}/calibration.enc" > /dev/null
"${acas}" encounters generate --count 300 --nominal-nmac-fraction 0.5 --seed 9101 \
  -o "${work}/eval.enc" > /dev/null

"${acas}" export --model "${model}" --key "${work}/signer.key" \
  --calibration-encounters "${work}/calibration.enc" -o "${work}/policy.blob" > "${work}/export.log"
"${acas}" eval --model "${model}" --calibration-set "${work}/calibration.enc" \
  --encounters "${work}/eval.enc" --trace "${work}/float-model.csv" \
  --json "${work}/float-model.json" > "${work}/eval-fmlp.log"
"${acas}" eval --model "${work}/policy.blob" --pubkey "${work}/signer.pub" \
  --encounters "${work}/eval.enc" --trace "${work}/blob.csv" --json "${work}/blob.json" \
  > "${work}/eval-blob.log"

grep -q "quantized as acas export does" "${work}/eval-fmlp.log" ||
  { echo "export_recipe_test: acas eval did not say how it quantized" >&2; exit 1; }
cmp "${work}/float-model.csv" "${work}/blob.csv" ||
  { echo "export_recipe_test: the .fmlp and its exported blob flew different advisories" >&2; exit 1; }
metrics() { /usr/bin/python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(json.dumps(d["metrics"], sort_keys=True))' "$1"; }
[ "$(metrics "${work}/float-model.json")" = "$(metrics "${work}/blob.json")" ] ||
  { echo "export_recipe_test: the .fmlp and its exported blob gave different metrics" >&2; exit 1; }
# The same with a look-ahead: the blob carries its horizon, flies with it, and flies as `acas eval
# --lookahead` of the .fmlp does; a blob is never flown with another horizon than its own.
"${acas}" export --model "${model}" --key "${work}/signer.key" --lookahead 5 \
  --calibration-encounters "${work}/calibration.enc" -o "${work}/policy-la.blob" > "${work}/export-la.log"
"${acas}" blob inspect "${work}/policy-la.blob" | grep -q '^look-ahead: *5 s$' ||
  { echo "export_recipe_test: the look-ahead blob's header does not say 5 s" >&2; exit 1; }
"${acas}" eval --model "${model}" --calibration-set "${work}/calibration.enc" --lookahead 5 \
  --encounters "${work}/eval.enc" --trace "${work}/float-model-la.csv" \
  --json "${work}/float-model-la.json" > "${work}/eval-fmlp-la.log"
"${acas}" eval --model "${work}/policy-la.blob" --pubkey "${work}/signer.pub" \
  --encounters "${work}/eval.enc" --trace "${work}/blob-la.csv" --json "${work}/blob-la.json" \
  > "${work}/eval-blob-la.log"
cmp "${work}/float-model-la.csv" "${work}/blob-la.csv" ||
  { echo "export_recipe_test: the .fmlp with --lookahead 5 and its look-ahead blob flew different advisories" >&2; exit 1; }
[ "$(metrics "${work}/float-model-la.json")" = "$(metrics "${work}/blob-la.json")" ] ||
  { echo "export_recipe_test: the .fmlp with --lookahead 5 and its look-ahead blob gave different metrics" >&2; exit 1; }
! cmp -s "${work}/blob.csv" "${work}/blob-la.csv" ||
  { echo "export_recipe_test: the look-ahead changed no advisory on these encounters" >&2; exit 1; }
if "${acas}" eval --model "${work}/policy-la.blob" --pubkey "${work}/signer.pub" --lookahead 7 \
  --encounters "${work}/eval.enc" > "${work}/eval-other-horizon.log" 2>&1; then
  echo "export_recipe_test: a 5 s blob was flown with a 7 s look-ahead" >&2; exit 1
fi
grep -q 'flies with a look-ahead of 5 s (its header), not 7 s' "${work}/eval-other-horizon.log" ||
  { echo "export_recipe_test: the refusal does not say why:" >&2; cat "${work}/eval-other-horizon.log" >&2; exit 1; }
models=$(dirname "$0")/../../models
"${acas}" blob verify "${models}/reference-lookahead.blob" --pubkey "${models}/reference-lookahead.pub" \
  > /dev/null && "${acas}" blob inspect "${models}/reference-lookahead.blob" | grep -q '^look-ahead: *5 s$' ||
  { echo "export_recipe_test: models/reference-lookahead.blob does not verify with a 5 s look-ahead" >&2; exit 1; }

# One spelling of the advisories: the manifest's output names are the DBC's Action values.
dbc=$(dirname "$0")/../../schemas/acas.dbc  # the checkout's, beside this script
dbc_names=$(grep -m1 '^VAL_ .* Action ' "${dbc}" | grep -o '"[^"]*"' | tr -d '"' | tr '\n' ' ' | sed 's/ $//')
[ -n "${dbc_names}" ] || { echo "export_recipe_test: no Action values in ${dbc}" >&2; exit 1; }
for blob in "${work}/policy.blob" "${models}/reference.blob" "${models}/reference-lookahead.blob"; do  # and the shipped ones
  "${acas}" blob inspect "${blob}" | sed -n '/^{$/,/^}$/p' > "${work}/manifest.json"
  names=$(/usr/bin/python3 -c 'import json,sys; print(" ".join(json.load(open(sys.argv[1]))["model"]["output_names"]))' "${work}/manifest.json")
  [ "${names}" = "${dbc_names}" ] ||
    { echo "export_recipe_test: ${blob}: manifest output_names '${names}' are not the DBC's '${dbc_names}'" >&2; exit 1; }
done
# acas verify of the blob's integer network, through the manifest's network_units: over a small
# box of normalised inputs, Q_COC below 1e9 everywhere (so "Y_4 >= 1e9" holds) and above -1e9
# (so "Y_4 <= 1e9" is violated, at an input the engine re-checks).
box_property() {  # OP BOUND -> a VNN-LIB file on stdout
  /usr/bin/python3 -c '
import sys
op, bound = sys.argv[1], sys.argv[2]
print("\n".join(["(declare-const X_%d Real)" % i for i in range(25)] +
                 ["(declare-const Y_%d Real)" % j for j in range(9)] +
                 ["(assert (>= X_%d 0.0))\n(assert (<= X_%d 0.01))" % (i, i) for i in range(25)] +
                 ["(assert (%s Y_4 %s))" % (op, bound)]))' "$1" "$2"
}
box_property '>=' 1e9 > "${work}/holds.vnnlib"
box_property '<=' 1e9 > "${work}/violated.vnnlib"
state_property() {  # OP BOUND -> the same over encounter states (acas verify --state's form)
  /usr/bin/python3 -c '
import sys
op, bound = sys.argv[1], sys.argv[2]
lo = [250, 0, 0, 3000, -100, -100, -260, 0, 0, 4, 0]
hi = [260, 0, 0, 4000, 100, 100, -250, 0, 0, 4, 0]
print("\n".join(["(declare-const X_%d Real)" % i for i in range(11)] +
                 ["(declare-const Y_%d Real)" % j for j in range(9)] +
                 ["(assert (>= X_%d %s))\n(assert (<= X_%d %s))" % (i, lo[i], i, hi[i]) for i in range(11)] +
                 ["(assert (%s Y_4 %s))" % (op, bound)]))' "$1" "$2"
}
state_property '>=' 1e9 > "${work}/state-holds.vnnlib"
state_property '<=' 1e9 > "${work}/state-violated.vnnlib"
"${acas}" verify --model "${work}/policy.blob" --pubkey "${work}/signer.pub" \
  --property "${work}/holds.vnnlib" --timeout 60 | tail -n 1 | grep -q '^holds' ||
  { echo "export_recipe_test: acas verify of the blob did not prove Y_4 < 1e9" >&2; exit 1; }
"${acas}" verify --model "${work}/policy.blob" --pubkey "${work}/signer.pub" \
  --property "${work}/violated.vnnlib" --json "${work}/violated.json" | tail -n 1 |
  grep -q '^violated (the counterexample above, re-checked by the runtime engine' ||
  { echo "export_recipe_test: acas verify of the blob found no witness of Y_4 <= 1e9" >&2; exit 1; }
/usr/bin/python3 -c 'import json,sys; c=json.load(open(sys.argv[1]))["counterexample"]; assert len(c["quantized_input"]) == 25 and len(c["output"]) == 9' "${work}/violated.json"
# Properties as export gates, decided on the integer network of the blob being sealed: one that
# holds is recorded in the manifest with its SHA-256; a violated one blocks the export and leaves
# the earlier blob as it was.
"${acas}" export --model "${model}" --key "${work}/signer.key" \
  --calibration-encounters "${work}/calibration.enc" --property "${work}/holds.vnnlib" \
  --state-property "${work}/state-holds.vnnlib" -o "${work}/proved.blob" > "${work}/proved.log"
"${acas}" blob inspect "${work}/proved.blob" | sed -n '/^{$/,/^}$/p' > "${work}/proved.json"
/usr/bin/python3 -c '
import hashlib, json, sys
p = json.load(open(sys.argv[1]))["properties"]
assert len(p) == 2 and [r["result"] for r in p] == ["holds"] * 2, p
assert [r["units"] for r in p] == ["network", "state"], p
for r, f in zip(p, sys.argv[2:]):
  assert r["sha256"] == hashlib.sha256(open(f, "rb").read()).hexdigest(), p
  assert r["seconds"] >= 0 and "boxes" in r, p' \
  "${work}/proved.json" "${work}/holds.vnnlib" "${work}/state-holds.vnnlib" ||
  { echo "export_recipe_test: the manifest does not record the property that holds" >&2; exit 1; }
cp "${work}/proved.blob" "${work}/before.blob"
if "${acas}" export --model "${model}" --key "${work}/signer.key" \
  --calibration-encounters "${work}/calibration.enc" --property "${work}/holds.vnnlib" \
  --property "${work}/violated.vnnlib" -o "${work}/proved.blob" > "${work}/blocked.log" \
  2> "${work}/blocked.txt"; then
  echo "export_recipe_test: a violated property did not block the export" >&2; exit 1
fi
grep -q "property gate(s) violated: .*violated.vnnlib: no blob written" "${work}/blocked.txt" &&
  cmp -s "${work}/before.blob" "${work}/proved.blob" ||
  { echo "export_recipe_test: the blocked export did not say why or touched the blob: $(cat "${work}/blocked.txt")" >&2; exit 1; }
# A violated state property blocks it the same way, after the engine's witness state.
if "${acas}" export --model "${model}" --key "${work}/signer.key" \
  --calibration-encounters "${work}/calibration.enc" \
  --state-property "${work}/state-violated.vnnlib" -o "${work}/proved.blob" \
  > "${work}/blocked-state.log" 2> "${work}/blocked-state.txt"; then
  echo "export_recipe_test: a violated state property did not block the export" >&2; exit 1
fi
[ "$(wc -l < "${work}/blocked-state.txt")" -eq 1 ] &&
  grep -q "property gate(s) violated: .*state-violated.vnnlib: no blob written" "${work}/blocked-state.txt" &&
  grep -q "the engine's witness, a state: s_0 = " "${work}/blocked-state.log" &&
  cmp -s "${work}/before.blob" "${work}/proved.blob" ||
  { echo "export_recipe_test: the blocked state export did not say why or touched the blob: $(cat "${work}/blocked-state.txt")" >&2; exit 1; }
# acas verify --state of the blob's integer network: the same answers.
"${acas}" verify --model "${work}/policy.blob" --pubkey "${work}/signer.pub" --state \
  --property "${work}/state-holds.vnnlib" --timeout 60 | tail -n 1 | grep -q '^holds' ||
  { echo "export_recipe_test: acas verify --state of the blob did not prove Y_4 < 1e9" >&2; exit 1; }
"${acas}" verify --model "${work}/policy.blob" --pubkey "${work}/signer.pub" --state \
  --property "${work}/state-violated.vnnlib" | tail -n 1 |
  grep -q '^violated (the counterexample above, re-checked by the observation builder and the runtime engine' ||
  { echo "export_recipe_test: acas verify --state of the blob found no witness of Y_4 <= 1e9" >&2; exit 1; }
# A blob sealed before network_units (the committed v1 reference blob) is refused network units,
# with the way out.
repo=$(dirname "$0")/../..
if "${acas}" verify --model "${repo}/tests/data/blob/v1-reference.blob" \
  --pubkey "${repo}/tests/data/blob/v1-reference.pub" \
  --property "${work}/holds.vnnlib" 2> "${work}/refused.txt"; then
  echo "export_recipe_test: network units were accepted for a blob without network_units" >&2; exit 1
fi
grep -q "records no network_units.*--physical" "${work}/refused.txt" ||
  { echo "export_recipe_test: the refusal does not say why: $(cat "${work}/refused.txt")" >&2; exit 1; }
echo "export_recipe_test: $(wc -l < "${work}/blob.csv") trace rows and the metrics are the same; output names as in the DBC; acas verify of the blob: holds and violated as they must; property gates (network and state units): recorded, and blocking"
