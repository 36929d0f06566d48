#!/usr/bin/env bash
# The demo (README): the whole path from training to advisories on the bus.
#   1. set up and build: the host toolchain, and the flight computer's static aarch64 binaries;
#   2. a policy: train the small preset by double DQN (or, with --shipped, take the reference
#      model in models/), evaluate it in closed loop through the int8 flight code beside the
#      unequipped ownship, export it as a signed blob;
#   3. the flight computer: boot the emulated aarch64 board (real Linux kernel, real vcan0), load
#      the blob onto it, stream intruder tracks to acas-fc over vcan0 and show each advisory as it
#      comes back; then the board's metrics beside the offline evaluator's for the same encounters;
#   4. a public ACAS Xu network through the same quantize-sign-verify path, and a tampered blob
#      refused.
# Everything it writes goes to out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."

shipped=""
case "${1:-}" in
  "") ;;
  --shipped) shipped=1 ;;
  *) echo "usage: tools/demo.sh [--shipped]   (--shipped: use models/ instead of training)" >&2; exit 2 ;;
esac

bash tools/setup.sh
jobs=$(nproc)
cmake --preset release >/dev/null
cmake --build --preset release --target acas -j "${jobs}"
cmake --preset aarch64 >/dev/null
cmake --build --preset aarch64 --target acas acas-fc -j "${jobs}"
bash tools/fce/fce.sh image --out build/aarch64/fce

acas=build/release/tools/acas/acas
board_acas=build/aarch64/tools/acas/acas
board_fc=build/aarch64/runtime/acas-fc
out=out/demo
rm -rf "${out}"
mkdir -p "${out}"
network=tests/data/nnet/ACASXU_run2a_1_1_batch_2000.nnet

step() { printf '\n== %s\n$ %s\n' "$1" "${*:2}"; "${@:2}"; }

step "a signing key for weight blobs" "${acas}" keygen -o "${out}/demo-signer"

step "an evaluation set as the paper builds it: half with an NMAC if the ownship does nothing" \
  "${acas}" encounters generate --count 5000 --nominal-nmac-fraction 0.5 --seed 7 -o "${out}/eval.enc"
step "what the set holds" "${acas}" encounters info "${out}/eval.enc"
if [ -n "${shipped}" ]; then
  model=models/reference.fmlp
  cp models/reference.blob "${out}/policy.blob"
  cp models/reference.pub "${out}/policy.pub"
  step "the shipped reference model: the reward-tuning study's certified winner (models/README.md)" \
    "${acas}" blob inspect "${out}/policy.blob"
else
  model="${out}/run/model.fmlp"
  step "train the small preset by double DQN (25 -> 3 x 64 -> 9, about a minute on 2 cores)" \
    "${acas}" train --config configs/train-small.json -o "${out}/run"
  step "closed-loop evaluation through the runtime engine, quantized as acas export does, beside the unequipped ownship" \
    "${acas}" eval --model "${model}" --encounters "${out}/eval.enc" --json "${out}/eval.json"
  step "export the policy as a signed blob, calibrated on observations in flight" \
    "${acas}" export --model "${model}" --key "${out}/demo-signer.key" \
    --calibration-encounters "${out}/eval.enc" -o "${out}/policy.blob"
  cp "${out}/demo-signer.pub" "${out}/policy.pub"
fi
step "evaluate the blob exactly as the flight computer loads it (verified, golden vectors run)" \
  "${acas}" eval --model "${out}/policy.blob" --pubkey "${out}/policy.pub" --encounters "${out}/eval.enc"
if "${acas}" plot --help >/dev/null 2>&1; then
  step "the policy: chosen advisory for each intruder position, head-on" "${acas}" plot policy \
    --model "${model}" -o "${out}/policy.png"
  if [ -z "${shipped}" ]; then
    step "the training curves" "${acas}" plot training --log "${out}/run/log.jsonl" -o "${out}/training.png"
  fi
fi

# The flight computer. The streamed set is small: the board is emulated instruction by
# instruction (no KVM), and every cycle is a round trip over vcan0.
step "encounters to stream to the flight computer" "${acas}" encounters generate --count 16 \
  --nominal-nmac-fraction 0.5 --seed 11 -o "${out}/stream.enc"
step "the offline evaluator on the same encounters, for comparison" "${acas}" eval \
  --model "${out}/policy.blob" --pubkey "${out}/policy.pub" --encounters "${out}/stream.enc" \
  --json "${out}/stream-offline.json"
step "boot the flight computer (aarch64, Linux, vcan0), arm the blob, stream the tracks over vcan0" \
  bash tools/fce/fce.sh run --image build/aarch64/fce --script tools/demo/flight_computer.sh \
  --out "${out}/board" --timeout 900 --live \
  --put "${board_fc}" --put "${board_acas}" \
  --put "${out}/policy.blob:/guest/data/policy.blob" \
  --put "${out}/policy.pub:/guest/data/signer.pub" \
  --put "${out}/stream.enc:/guest/data/stream.enc"
printf '\n== the flight computer over vcan0 against the offline evaluator, same blob and encounters\n'
python3 - "${out}/board/report.json" "${out}/stream-offline.json" <<'PY'
import json, sys
board = json.load(open(sys.argv[1]))["metrics"]
offline = json.load(open(sys.argv[2]))["metrics"]
print(f"{'':12}{'board (vcan0)':>16}{'offline':>12}")
for key, name in (("p_nmac", "P(NMAC)"), ("p_alert", "P(Alert)"), ("p_reversal", "P(Reversal)")):
    print(f"{name:12}{board[key]['value']:>16.4f}{offline[key]['value']:>12.4f}")
same = all(board[k]["count"] == offline[k]["count"] for k in ("p_nmac", "p_alert", "p_reversal"))
print("the same counts" if same else "the counts differ")
sys.exit(0 if same else 1)
PY
echo "the CAN traffic, as candump -L writes it: ${out}/board/can.log (read it with: ${acas} decode)"

step "import the public ACAS Xu network (float)" "${acas}" import-nnet "${network}" -o "${out}/acasxu_1_1.model"
step "quantize to int8 and export a signed blob" "${acas}" export --model "${out}/acasxu_1_1.model" \
  --key "${out}/demo-signer.key" -o "${out}/acasxu_1_1.blob"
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
