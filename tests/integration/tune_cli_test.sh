#!/usr/bin/env bash
# `acas tune` as a user runs it, with real `acas tune task` subprocesses on the local executor:
# a tiny study (2 x 16 network, a few thousand steps, 300 encounters) runs to the end; the same
# study killed with SIGKILL mid-way resumes without losing or repeating a completed run, and its
# initial-design trials have the same metrics as the uninterrupted one (same seeds); rescore
# changes values without running anything; hand overrides queue trials; bad input is one line,
# a non-zero exit, and leaves the study as it was. Usage: tune_cli_test.sh ACAS_BINARY
set -euo pipefail
acas=$1
work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
fail() { echo "tune_cli_test: $*" >&2; exit 1; }

# The tiny training run every tuning test trains (seconds each).
cp "$(dirname "$0")/../data/tune/train-tiny.json" "${work}/train.json"
cat > "${work}/tune.json" <<'JSON'
{
  "seed": 5, "training": "train.json",
  "initial_design": 3, "trials": 4, "concurrency": 2, "seeds_per_trial": 2,
  "evaluation": {"generate": {"count": 300, "nominal_nmac_fraction": 0.5, "seed": 7},
                 "calibration_encounters": 40},
  "proposer": {"restarts": 2, "ei_candidates": 200, "ei_starts": 2},
  "executor": {"kind": "local", "threads_per_task": 1, "local": {"processes": 2}}
}
JSON

invocations() { cat "$1".runs/trial-*/seed-*/task.log 2>/dev/null | wc -l; }
metrics_of() { sed -n '/"metrics"/,/^  }/p' "$1"; }

# 1. A whole study.
"${acas}" tune run --config "${work}/tune.json" --study "${work}/a.db" > "${work}/a.log" 2>&1 ||
  { cat "${work}/a.log" >&2; fail "the study failed"; }
"${acas}" tune status --study "${work}/a.db" > "${work}/a.status"
[ "$(grep -c ' done ' "${work}/a.status")" -eq 4 ] || { cat "${work}/a.status" >&2; fail "not 4 done trials"; }
grep -q ' ei ' "${work}/a.status" || fail "no trial was proposed by expected improvement"
grep -q '"command": "acas tune run --config' "${work}/a.db.runs/provenance.json" ||
  fail "the study records no command line"
[ "$(invocations "${work}/a.db")" -eq 8 ] || fail "$(invocations "${work}/a.db") task invocations for 8 runs"

# 2. The same study killed with SIGKILL once two runs are recorded, then resumed.
"${acas}" tune run --config "${work}/tune.json" --study "${work}/b.db" > "${work}/b.log" 2>&1 &
pid=$!
for _ in $(seq 1 1200); do
  [ "$(grep -c ': done, re-weighted P(NMAC)' "${work}/b.log" || true)" -ge 2 ] && break
  sleep 0.05
done
kill -9 "${pid}" 2>/dev/null || true
wait "${pid}" 2>/dev/null || true
grep -q "study complete" "${work}/b.log" && fail "the study finished before it could be killed"
grep ': done, re-weighted P(NMAC)' "${work}/b.log" | sed 's/trial \([0-9]*\) seed \([0-9]*\):.*/\1 \2/' > "${work}/recorded"
[ "$(wc -l < "${work}/recorded")" -ge 2 ] || fail "fewer than 2 runs recorded before the kill"
while read -r t k; do
  run=$(printf '%s/b.db.runs/trial-%04d/seed-%d' "${work}" "${t}" "${k}")
  sha256sum "${run}/result.json" >> "${work}/before.sha"
done < "${work}/recorded"
"${acas}" tune resume --study "${work}/b.db" > "${work}/b2.log" 2>&1 ||
  { cat "${work}/b2.log" >&2; fail "the resume failed"; }
sha256sum -c --quiet "${work}/before.sha" || fail "a completed run was redone after the resume"
while read -r t k; do
  run=$(printf '%s/b.db.runs/trial-%04d/seed-%d' "${work}" "${t}" "${k}")
  [ "$(wc -l < "${run}/task.log")" -eq 1 ] || fail "completed run ${t}/${k} ran again"
done < "${work}/recorded"
"${acas}" tune status --study "${work}/b.db" > "${work}/b.status"
[ "$(grep -c ' done ' "${work}/b.status")" -eq 4 ] || { cat "${work}/b.status" >&2; fail "resumed study not complete"; }
grep -q ': resumes' "${work}/b2.log" || echo "tune_cli_test: note: no run was in flight at the kill"

# 3. Same seeds, same metrics: the initial design of both studies.
for t in 1 2 3; do
  for k in 0 1; do
    ra=$(printf '%s/a.db.runs/trial-%04d/seed-%d/result.json' "${work}" "${t}" "${k}")
    rb=$(printf '%s/b.db.runs/trial-%04d/seed-%d/result.json' "${work}" "${t}" "${k}")
    [ "$(metrics_of "${ra}")" = "$(metrics_of "${rb}")" ] && [ -n "$(metrics_of "${ra}")" ] ||
      fail "trial ${t} seed ${k}: other metrics in the killed-and-resumed study"
  done
done

# 4. Rescore: other values, nothing run.
before=$(invocations "${work}/a.db")
"${acas}" tune rescore --study "${work}/a.db" --weights 0.3,0.4,0.3 --targets 0.01,0.2,0.01 > /dev/null
"${acas}" tune status --study "${work}/a.db" > "${work}/a.rescored"
[ "$(grep -c ' done ' "${work}/a.rescored")" -eq 4 ] || fail "rescore lost trials"
cmp -s "${work}/a.status" "${work}/a.rescored" && fail "rescore changed no value"
[ "$(invocations "${work}/a.db")" -eq "${before}" ] || fail "rescore ran tasks"

# 5. Hand overrides queue trials; resume runs them.
"${acas}" tune sweep --study "${work}/a.db" --from 1 --to 2 --count 1 > /dev/null
"${acas}" tune box --study "${work}/a.db" --around 1 --half-widths 0.05,0.05,0 --count 1 > /dev/null
"${acas}" tune resume --study "${work}/a.db" > /dev/null 2>&1 || fail "resume after overrides failed"
"${acas}" tune status --study "${work}/a.db" > "${work}/a.final"
grep -q '^5 *sweep .* done' "${work}/a.final" || { cat "${work}/a.final" >&2; fail "sweep trial not run"; }
grep -q '^6 *box .* done' "${work}/a.final" || fail "box trial not run"

# 6. Bad input: one line, exit non-zero, nothing changed.
expect_error() {  # PATTERN COMMAND...: fails unless COMMAND fails with one line matching PATTERN
  local pattern=$1
  shift
  if "$@" > /dev/null 2> "${work}/err"; then fail "accepted: $*"; fi
  grep -q -- "${pattern}" "${work}/err" || fail "unexpected message for $*: $(cat "${work}/err")"
  [ "$(wc -l < "${work}/err")" -eq 1 ] || fail "more than one line for $*: $(cat "${work}/err")"
}
sha_a=$(sha256sum "${work}/a.db")
sed 's/"seed": 5,/"seed": 5, "parameters": [{"name": "alert", "lower": -1.5}],/' "${work}/tune.json" > "${work}/bounds.json"
expect_error "bounds.json: /parameters/0/lower" "${acas}" tune run --config "${work}/bounds.json" --study "${work}/c.db"
[ ! -e "${work}/c.db" ] || fail "a refused config left a study file"
expect_error "exists" "${acas}" tune run --config "${work}/tune.json" --study "${work}/a.db"
expect_error "no trial 99" "${acas}" tune sweep --study "${work}/a.db" --from 1 --to 99 --count 2
echo "not a study" > "${work}/x.db"
expect_error "x.db" "${acas}" tune resume --study "${work}/x.db"
sed 's/"kind": "local"/"kind": "slurm"/' "${work}/tune.json" > "${work}/slurm.json"
mkdir "${work}/empty-path"
expect_error "sbatch not found" env PATH="${work}/empty-path" "${acas}" tune run --config "${work}/slurm.json" --study "${work}/d.db"
[ ! -e "${work}/d.db" ] || fail "an unreachable Slurm left a study file"
[ "${sha_a}" = "$(sha256sum "${work}/a.db")" ] || fail "bad input changed the study"
echo "tune_cli_test: 4-trial study ran; killed study resumed, $(wc -l < "${work}/recorded") completed runs kept, none repeated; same metrics; rescore, overrides and refusals ok"
