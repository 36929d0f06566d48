#!/usr/bin/env bash
# One export recipe: `acas eval` of a float model flies the network that `acas export` seals from
# it. Evaluating the .fmlp (calibrated on the same encounters) and evaluating the exported blob as
# the flight computer loads it give the same metrics and the same advisory trace, cycle for
# cycle. Usage: export_recipe_test.sh ACAS_BINARY MODEL.fmlp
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
# One spelling of the advisories: the manifest's output names are the DBC's Action values.
dbc=$(dirname "$0")/../../schemas/acas.dbc
"${acas}" blob inspect "${work}/policy.blob" | sed -n '/^{$/,/^}$/p' > "${work}/manifest.json"
names=$(/usr/bin/python3 -c 'import json,sys; print(" ".join(json.load(open(sys.argv[1]))["model"]["output_names"]))' "${work}/manifest.json")
dbc_names=$(grep -m1 '^VAL_ .* Action ' "${dbc}" | grep -o '"[^"]*"' | tr -d '"' | tr '\n' ' ' | sed 's/ $//')
[ -n "${dbc_names}" ] && [ "${names}" = "${dbc_names}" ] ||
  { echo "export_recipe_test: manifest output_names '${names}' are not the DBC's '${dbc_names}'" >&2; exit 1; }
echo "export_recipe_test: $(wc -l < "${work}/blob.csv") trace rows and the metrics are the same; output names as in the DBC"
