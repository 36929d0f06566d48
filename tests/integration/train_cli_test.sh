#!/usr/bin/env bash
# `acas train` as a user runs it: a run killed with SIGKILL resumes from its last checkpoint and
# ends with the same model as an uninterrupted run; a bad config is one message, a non-zero exit,
# and leaves an existing run directory untouched. Usage: train_cli_test.sh ACAS_BINARY
set -euo pipefail
acas=$1
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT

cat > "${work}/tiny.json" <<'JSON'
{
  "seed": 3, "total_steps": 40000, "environments": 8, "threads": 2,
  "network": {"hidden": [32, 32]},
  "dqn": {"batch_size": 64, "replay_capacity": 20000, "warmup_steps": 1000},
  "exploration": {"decay_steps": 20000},
  "logging": {"log_every_steps": 4000, "checkpoint_every_steps": 4000},
  "evaluation": {"every_steps": 0, "encounters": 50}
}
JSON

"${acas}" train --config "${work}/tiny.json" -o "${work}/whole" > /dev/null 2>&1
# The run directory says what made it: the command line and the config by SHA-256.
grep -q '"command": "acas train --config' "${work}/whole/provenance.json" ||
  { echo "train_cli_test: the run records no command line" >&2; exit 1; }
grep -q "\"sha256\": \"$(sha256sum "${work}/tiny.json" | cut -c1-64)\"" "${work}/whole/provenance.json" ||
  { echo "train_cli_test: the run records no SHA-256 of its config" >&2; exit 1; }

"${acas}" train --config "${work}/tiny.json" -o "${work}/killed" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ -f "${work}/killed/checkpoint.bin" ] && break
  sleep 0.05
done
kill -9 "${pid}" 2>/dev/null || true
wait "${pid}" 2>/dev/null || true
if [ -f "${work}/killed/model.fmlp" ]; then
  echo "train_cli_test: the run finished before it could be killed; nothing was tested" >&2
  exit 1
fi
resumed=$("${acas}" train --config "${work}/tiny.json" -o "${work}/killed" 2>&1 >/dev/null | grep -c "resuming" || true)
[ "${resumed}" -ge 1 ] || { echo "train_cli_test: the second run did not resume" >&2; exit 1; }
cmp "${work}/whole/model.fmlp" "${work}/killed/model.fmlp" ||
  { echo "train_cli_test: the resumed run ended with another model" >&2; exit 1; }
# The log has each step once, however the run was cut.
steps=$(grep -c '"type":"train"' "${work}/killed/log.jsonl")
[ "${steps}" -eq 10 ] || { echo "train_cli_test: ${steps} train log lines, expected 10" >&2; exit 1; }

# A bad config: one line naming the file and the key, exit 1, the finished run untouched.
sha_before=$(sha256sum "${work}/whole/model.fmlp" "${work}/whole/checkpoint.bin")
echo '{"dqn": {"learning_rate": 5}}' > "${work}/bad.json"
if "${acas}" train --config "${work}/bad.json" -o "${work}/whole" 2> "${work}/err"; then
  echo "train_cli_test: a bad config was accepted" >&2
  exit 1
fi
grep -q "bad.json: /dqn/learning_rate" "${work}/err" ||
  { echo "train_cli_test: unexpected message: $(cat "${work}/err")" >&2; exit 1; }
[ "$(wc -l < "${work}/err")" -eq 1 ] || { echo "train_cli_test: more than one line" >&2; exit 1; }
[ "${sha_before}" = "$(sha256sum "${work}/whole/model.fmlp" "${work}/whole/checkpoint.bin")" ]
echo "train_cli_test: killed run resumed to the identical model; bad config refused"
