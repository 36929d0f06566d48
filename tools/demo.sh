#!/usr/bin/env bash
# The demo (README): set up, build, import a public ACAS Xu network, quantize it to int8, sign it
# into a weight blob, verify and arm it as the flight code does, and print its advisories for a
# few encounter geometries beside the float network's. Everything it writes goes to out/demo/.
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
