#!/usr/bin/env bash
# Training throughput, ours against PyTorch, in one go: double-DQN updates per second on
# 25 -> 7 x 512 -> 9 at batch 256 (tools/bench/train_bench.cc, tools/bench/torch_dqn_bench.py).
# Builds nothing:
#
#   tools/bench/train_vs_torch.sh BUILD/tools/bench/train_bench [OUT_DIR]
#
# ROUNDS (default 3) rounds, each: ours at 1 and 2 threads in both precisions (fp32 products,
# and bf16 operands with fp32 sums: dqn.precision), then PyTorch at 1 and 2 threads in fp32 and
# under its bf16 autocast, so
# that a machine whose load drifts (a shared VM) moves both sides of a round alike. Each side
# runs once with libgomp's default wait policy and once with OMP_WAIT_POLICY=PASSIVE (spinning
# idle OpenMP workers cost a lot when the cores are shared, and in PyTorch they also spin against
# OpenBLAS's own threads); a round's ratio is ours / PyTorch, each side's best variant at the
# same thread count, and the summary is the median of the rounds' ratios. PyTorch runs without
# OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE, so OpenBLAS picks its kernels for this CPU itself, and
# with ATEN_CPU_CAPABILITY=avx512. JSON of every run is kept in OUT_DIR.
set -euo pipefail

if [[ $# -lt 1 || ! -x $1 ]]; then
  echo "usage: $0 PATH/TO/train_bench [OUT_DIR]" \
    "(env: ROUNDS, MIN_TIME, TORCH_ARGS, TORCH_CPU_CAPABILITY, PYTHON)" >&2
  exit 2
fi
bench=$1
out=${2:-$(mktemp -d /tmp/train_vs_torch.XXXXXX)}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
rounds=${ROUNDS:-3}
min_time=${MIN_TIME:-3}
python=${PYTHON:-/usr/bin/python3}
torch_args=${TORCH_ARGS:---mode both --adam-foreach off --precision both --warmup 10 --updates 50 --repetitions 3}
# ATen's own element-wise kernels stop at AVX2 unless asked; ours are built with -march=native.
capability=${TORCH_CPU_CAPABILITY:-avx512}

echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for ((r = 1; r <= rounds; ++r)); do
  for policy in default PASSIVE; do
    echo "round $r/$rounds: ours, OMP_WAIT_POLICY=$policy" >&2
    wait_env=()
    [[ $policy == default ]] || wait_env=(OMP_WAIT_POLICY="$policy")
    env "${wait_env[@]}" "$bench" --benchmark_min_time="$min_time" --benchmark_format=json \
      --benchmark_out_format=json --benchmark_out="$out/ours_${r}_${policy}.json" >/dev/null
  done
  for threads in 1 2; do
    for policy in default PASSIVE; do
      echo "round $r/$rounds: pytorch, $threads thread(s), OMP_WAIT_POLICY=$policy" >&2
      wait_env=()
      [[ $policy == default ]] || wait_env=(OMP_WAIT_POLICY="$policy")
      # shellcheck disable=SC2086  # torch_args is a list of flags
      env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE ATEN_CPU_CAPABILITY="$capability" "${wait_env[@]}" \
        "$python" "$here/torch_dqn_bench.py" --threads "$threads" $torch_args \
        >"$out/torch_${r}_t${threads}_${policy}.json"
    done
  done
done

"$python" - "$out" "$rounds" <<'EOF'
import glob, json, os, statistics, sys

out, rounds = sys.argv[1], int(sys.argv[2])
# train_bench's second argument: the learner's products in fp32, or bf16 with fp32 sums.
precisions = ("fp32", "bf16")
summary = {"out_dir": out, "rounds": []}
for r in range(1, rounds + 1):
    row = {"round": r}
    for path in glob.glob(os.path.join(out, f"ours_{r}_*.json")):
        policy = path.rsplit("_", 1)[1][:-5]
        for b in json.load(open(path))["benchmarks"]:
            key = f"ours_{precisions[int(b['bf16'])]}_t{int(b['eigen_threads'])}"
            if b["items_per_second"] > row.get(key, 0):
                row[key] = b["items_per_second"]
                row[f"{key}_variant"] = f"wait={policy}"
    for t in (1, 2):
        for tp in precisions:
            best = None
            for path in glob.glob(os.path.join(out, f"torch_{r}_t{t}_*.json")):
                policy = path.rsplit("_", 1)[1][:-5]
                for res in json.load(open(path))["results"]:
                    v = res["median_updates_per_s"]
                    if res.get("precision", "fp32") == tp and (best is None or v > best[0]):
                        best = (v, f"{res['mode']}, foreach={res['adam_foreach']}, wait={policy}")
            if best is not None:
                row[f"torch_{tp}_t{t}"], row[f"torch_{tp}_t{t}_variant"] = best
    summary["rounds"].append(row)
# Each of ours against PyTorch in fp32 (the issue's comparison) and, where it was timed,
# against PyTorch's own mixed precision (autocast to bf16).
pairs = [(p, tp) for p in precisions for tp in precisions
         if all(f"torch_{tp}_t1" in x for x in summary["rounds"])]
for x in summary["rounds"]:
    for t in (1, 2):
        for p, tp in pairs:
            x[f"ratio_{p}_vs_{tp}_t{t}"] = x[f"ours_{p}_t{t}"] / x[f"torch_{tp}_t{t}"]
for t in (1, 2):
    names = [f"ours_{p}_t{t}" for p in precisions] + [f"torch_{tp}_t{t}" for _, tp in pairs]
    names += [f"ratio_{p}_vs_{tp}_t{t}" for p, tp in pairs]
    for name in dict.fromkeys(names):
        summary[f"median_{name}"] = statistics.median(x[name] for x in summary["rounds"])
torch_meta = json.load(open(sorted(glob.glob(os.path.join(out, "torch_1_t1_*.json")))[0]))
summary["torch_version"] = torch_meta["torch_version"]
summary["torch_cpu_capability"] = next(
    (l.split(":")[1].strip() for l in torch_meta["torch_config"].splitlines()
     if "CPU capability" in l), None)
summary["torch_blas"] = {k: torch_meta["blas"].get(k) for k in
                         ("openblas_config", "openblas_corename", "mapped_libraries")}
json.dump(summary, open(os.path.join(out, "summary.json"), "w"), indent=2)

print(f"{'round':>5} {'threads':>7} {'ours':>5} {'ours upd/s':>11} {'torch':>5} "
      f"{'torch upd/s':>12} {'ours/torch':>10}  variants (ours; torch)")
for x in summary["rounds"]:
    for t in (1, 2):
        for p, tp in pairs:
            print(f"{x['round']:>5} {t:>7} {p:>5} {x[f'ours_{p}_t{t}']:>11.2f} {tp:>5} "
                  f"{x[f'torch_{tp}_t{t}']:>12.2f} {x[f'ratio_{p}_vs_{tp}_t{t}']:>9.2f}x  "
                  f"{x[f'ours_{p}_t{t}_variant']}; {x[f'torch_{tp}_t{t}_variant']}")
for t in (1, 2):
    for p, tp in pairs:
        print(f"median over rounds, {t} thread(s): ours {p} "
              f"{summary[f'median_ours_{p}_t{t}']:.2f} upd/s, PyTorch {tp} "
              f"{summary[f'median_torch_{tp}_t{t}']:.2f} upd/s, ours/PyTorch "
              f"{summary[f'median_ratio_{p}_vs_{tp}_t{t}']:.2f}x (goal >= 3x)")
print(f"PyTorch {summary['torch_version']} (ATen {summary['torch_cpu_capability']}), BLAS: "
      f"{summary['torch_blas']['openblas_config']} (core {summary['torch_blas']['openblas_corename']}); "
      f"JSON in {out}")
EOF
