#!/usr/bin/env bash
# The demo (README): set up, build; train the small preset by double DQN, evaluate it in closed
# loop through the int8 flight code against the unequipped baseline, export it as a signed blob
# and evaluate the blob as the flight computer loads it; then the same signing path with a
# public ACAS Xu network, and a tampered blob refused. Everything it writes goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release --target acas -j "$(nproc)"

acas=build/release/tools/acas/acas
out=out/demo
rm -rf "${out}"
mkdir -p "${out}"
network=tests/data/nnet/ACASXU_run2a_1_1_batch_2000.nnet

step() { printf '\n== %s\n$ %s\n' "$1" "${*:2}"; "${@:2}"; }

step "a signing key for weight blobs" "${acas}" keygen -o "${out}/demo-signer"

step "an evaluation set as the paper builds it: half with an NMAC if the ownship does nothing" \
  "${acas}" encounters generate --count 5000 --nominal-nmac-fraction 0.5 --seed 7 -o "${out}/eval.enc"
step "what the set holds" "${acas}" encounters info "${out}/eval.enc"
step "train the small preset by double DQN (25 -> 3 x 64 -> 9, about a minute on 2 cores)" \
  "${acas}" train --config configs/train-small.json -o "${out}/run"
step "closed-loop evaluation through the int8 runtime engine, beside the unequipped ownship" \
  "${acas}" eval --model "${out}/run/model.fmlp" --encounters "${out}/eval.enc" --json "${out}/eval.json"
step "export the trained policy as a signed blob, calibrated on observations in flight" \
  "${acas}" export --model "${out}/run/model.fmlp" --key "${out}/demo-signer.key" \
  --calibration-encounters "${out}/eval.enc" -o "${out}/policy.blob"
step "evaluate the blob exactly as the flight computer loads it (verified, golden vectors run)" \
  "${acas}" eval --model "${out}/policy.blob" --pubkey "${out}/demo-signer.pub" --encounters "${out}/eval.enc"
if "${acas}" plot --help >/dev/null 2>&1; then
  step "the policy: chosen advisory for each intruder position, head-on" "${acas}" plot policy \
    --model "${out}/run/model.fmlp" -o "${out}/policy.png"
  step "the training curves" "${acas}" plot training --log "${out}/run/log.jsonl" -o "${out}/training.png"
fi
step "import the public ACAS Xu network (float)" "${acas}" import-nnet "${network}" -o "${out}/acasxu_1_1.model"
step "quantize to int8 and export a signed blob" "${acas}" export --model "${out}/acasxu_1_1.model" \
  --key "${out}/demo-signer.key" -o "${out}/acasxu_1_1.blob"
step "what the blob says about itself" "${acas}" blob inspect "${out}/acasxu_1_1.blob"
step "verify and arm it as the flight code does" "${acas}" blob verify "${out}/acasxu_1_1.blob" \
  --pubkey "${out}/demo-signer.pub"
step "advisories for a few encounters (int8 blob beside the float network)" "${acas}" blob run \
  "${out}/acasxu_1_1.blob" --pubkey "${out}/demo-signer.pub" --input tools/demo/acasxu_encounters.csv \
  --float-model "${out}/acasxu_1_1.model"

# A blob altered after signing is refused, and the tool says why.
cp "${out}/acasxu_1_1.blob" "${out}/tampered.blob"
printf '\x01' | dd of="${out}/tampered.blob" bs=1 seek=200 conv=notrunc status=none
printf '\n== a tampered copy is refused\n$ %s blob verify %s --pubkey %s\n' "${acas}" "${out}/tampered.blob" "${out}/demo-signer.pub"
if "${acas}" blob verify "${out}/tampered.blob" --pubkey "${out}/demo-signer.pub"; then
  echo "demo: the tampered blob was accepted" >&2
  exit 1
fi
printf '\ndemo: done; files in %s\n' "${out}"
