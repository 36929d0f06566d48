#!/usr/bin/env bash
# The Slurm executor against a real one-node cluster: munge, slurmctld and slurmd (Debian's
# slurm-wlm) configured and started on localhost by this script (DESIGN.md, "Facts verified"),
# then the same tiny study through sbatch job arrays and through the local executor: the same
# seeds must give the same metrics. Needs root (skipped, exit 77, otherwise: the daemons run as
# root and munge) and the packages, which the README's test command installs (tools/setup.sh
# --slurm): without them it fails. Any failure is one line saying why. Stops only the daemons it
# started. Usage: tune_slurm_test.sh ACAS_BINARY
set -euo pipefail
acas=$(readlink -f "$1")
[ "$(id -u)" -eq 0 ] || { echo "tune_slurm_test: needs root to start munged, slurmctld and slurmd; skipped"; exit 77; }
for tool in munged mungekey slurmctld slurmd sbatch squeue sinfo runuser; do
  command -v "${tool}" > /dev/null ||
    { echo "tune_slurm_test: ${tool} is not installed; run tools/setup.sh --slurm" >&2; exit 1; }
done
work=$(mktemp -d /tmp/tune_slurm_test.XXXXXX)
chmod 755 "${work}"
pids=()
# The daemons are not our children, so wait for them by polling: slurmctld saves its state on
# SIGTERM, and removing the directory under it would race that save. The test's own exit status
# is kept; a leftover temporary directory is reported, not failed on.
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do kill "${pid}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 100); do kill -0 "${pid}" 2>/dev/null || break; sleep 0.1; done
  done
  rm -rf "${work}" 2>/dev/null || echo "tune_slurm_test: could not remove ${work}" >&2
  exit "${status}"
}
trap cleanup EXIT
fail() {  # one line: the reason, then the last line of each daemon log there is
  local last
  last=$(tail -qn1 "${work}"/*.log "${work}"/munge/*.log 2>/dev/null | tr '\n' ' ' | cut -c1-400 || true)
  echo "tune_slurm_test: $*${last:+ (last log lines: ${last})}" >&2
  exit 1
}
wait_for_pid_file() {  # FILE DAEMON
  for _ in $(seq 1 100); do [ -s "$1" ] && return 0; sleep 0.1; done
  fail "$2 did not start (no pid file $1)"
}
host=$(hostname -s)

# munge: its own key and socket in the work directory, run as the munge user.
mkdir -p "${work}/munge" "${work}/munge-run"
chown munge:munge "${work}/munge" "${work}/munge-run"
chmod 700 "${work}/munge"
chmod 755 "${work}/munge-run"
runuser -u munge -- mungekey -c -k "${work}/munge/munge.key" 2> /dev/null || fail "mungekey could not create a key"
chmod 400 "${work}/munge/munge.key"
socket="${work}/munge-run/munge.socket"
runuser -u munge -- munged --key-file="${work}/munge/munge.key" --socket="${socket}" \
  --pid-file="${work}/munge-run/munged.pid" --log-file="${work}/munge/munged.log" \
  --seed-file="${work}/munge/seed" 2> /dev/null || fail "munged did not start"
wait_for_pid_file "${work}/munge-run/munged.pid" munged
pids+=("$(cat "${work}/munge-run/munged.pid")")

mkdir -p "${work}/state" "${work}/spool"
cat > "${work}/slurm.conf" <<CONF
ClusterName=acastest
SlurmctldHost=${host}
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=${socket}
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
StateSaveLocation=${work}/state
SlurmdSpoolDir=${work}/spool
SlurmctldPidFile=${work}/slurmctld.pid
SlurmdPidFile=${work}/slurmd.pid
SlurmctldLogFile=${work}/slurmctld.log
SlurmdLogFile=${work}/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=${host} CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="${work}/slurm.conf"
slurmctld -i 2> /dev/null || fail "slurmctld did not start"
wait_for_pid_file "${work}/slurmctld.pid" slurmctld
pids+=("$(cat "${work}/slurmctld.pid")")
slurmd 2> /dev/null || fail "slurmd did not start"
wait_for_pid_file "${work}/slurmd.pid" slurmd
pids+=("$(cat "${work}/slurmd.pid")")
for _ in $(seq 1 300); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 0.1
done
sinfo -h -o %T 2> /dev/null | grep -q idle ||
  fail "the node did not come up idle: $(sinfo 2>&1 | tr '\n' ' ')"

# The tiny training run every tuning test trains (seconds each).
cp "$(dirname "$0")/../data/tune/train-tiny.json" "${work}/train.json"
write_config() {  # EXECUTOR_JSON FILE
  cat > "$2" <<JSON
{
  "seed": 5, "training": "train.json", "initial_design": 2, "trials": 2, "seeds_per_trial": 2,
  "concurrency": 2,
  "evaluation": {"generate": {"count": 200, "nominal_nmac_fraction": 0.5, "seed": 7},
                 "calibration_encounters": 40},
  "executor": $1
}
JSON
}
write_config '{"kind": "slurm", "threads_per_task": 1, "slurm": {"time_limit": "00:10:00", "poll_seconds": 0.5}}' "${work}/slurm.json"
write_config '{"kind": "local", "threads_per_task": 1, "local": {"processes": 2}}' "${work}/local.json"

"${acas}" tune run --config "${work}/slurm.json" --study "${work}/s.db" > "${work}/s.log" 2>&1 ||
  fail "the Slurm study failed: $(tail -3 "${work}/s.log")"
"${acas}" tune run --config "${work}/local.json" --study "${work}/l.db" > "${work}/l.log" 2>&1 ||
  fail "the local study failed"
ls "${work}"/s.db.runs/trial-0001/slurm-*_0.out > /dev/null || fail "no Slurm output: the tasks did not run under Slurm"
metrics_of() { sed -n '/"metrics"/,/^  }/p' "$1"; }
for t in 1 2; do
  for k in 0 1; do
    rs=$(printf '%s/s.db.runs/trial-%04d/seed-%d/result.json' "${work}" "${t}" "${k}")
    rl=$(printf '%s/l.db.runs/trial-%04d/seed-%d/result.json' "${work}" "${t}" "${k}")
    [ -n "$(metrics_of "${rs}")" ] && [ "$(metrics_of "${rs}")" = "$(metrics_of "${rl}")" ] ||
      fail "trial ${t} seed ${k}: other metrics on Slurm than locally"
  done
done
echo "tune_slurm_test: 2 trials x 2 seeds as sbatch job arrays on a one-node cluster; same metrics as the local executor"
