#!/usr/bin/env python3
"""Prints the headline ratios of one mlp_bench run (stdlib only).

    build/x86/tools/bench/mlp_bench --benchmark_repetitions=5 \
        --benchmark_report_aggregates_only=true --benchmark_format=json > bench.json
    python3 tools/bench/ratios.py bench.json

Uses the median of the repetitions when there are any, else the single run. `per_inference` is
CPU seconds per batch row (Google Benchmark's rates use CPU time).
"""
import json
import sys


def median_rows(results):
    """run name -> its median aggregate, or its only run when there are no repetitions."""
    rows = {}
    for bench in results["benchmarks"]:
        name = bench.get("run_name", bench["name"])
        if bench.get("run_type") == "aggregate":
            if bench.get("aggregate_name") == "median":
                rows[name] = bench
        elif name not in rows:
            rows[name] = bench
    return rows


def fmt_time(seconds):
    return f"{seconds * 1e6:9.2f} us"


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        results = json.load(f)
    rows = median_rows(results)
    t = {name: row["per_inference"] for name, row in rows.items() if "per_inference" in row}
    ctx = results.get("context", {})
    print(f"host: {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} cpus, "
          f"{ctx.get('mhz_per_cpu', '?')} MHz, eigen: {ctx.get('eigen_simd', '?')}")
    print()
    print("per inference (median):")
    for name in sorted(t):
        extra = ""
        bps = rows.get(name, {}).get("bytes_per_second")
        if bps:
            extra = f"   {bps / 1e9:6.1f} GB/s"
        print(f"  {name:28s} {fmt_time(t[name])}{extra}")

    def ratio(a, b):
        return f"{a / b:.2f}x" if a and b else "-"

    e1 = t.get("eigen_f32/batch:1")
    e32 = t.get("eigen_f32/batch:32")
    n1 = t.get("naive_f32/batch:1")
    for prec, stream_name in (("int8", "stream_read"), ("int16", "stream_read16")):
        stream = t.get(stream_name)
        kernels = sorted({n.split("/")[1] for n in t if n.startswith(prec + "/")})
        if not kernels:
            continue
        print()
        print(f"{prec + ' kernel':14s} {'b1 / stream':>12s} {'eigen/q b1':>11s} {'eigen/q b32':>12s}"
              f" {'naive/q b1':>11s} {'int16/int8 b1':>14s} {'int16/int8 b32':>15s}")
        for k in kernels:
            b1 = t.get(f"{prec}/{k}/batch:1")
            b32 = t.get(f"{prec}/{k}/batch:32")
            cost1 = ratio(b1, t.get(f"int8/{k}/batch:1")) if prec == "int16" else ""
            cost32 = ratio(b32, t.get(f"int8/{k}/batch:32")) if prec == "int16" else ""
            print(f"{k:14s} {ratio(b1, stream):>12s} {ratio(e1, b1):>11s} {ratio(e32, b32):>12s}"
                  f" {ratio(n1, b1):>11s} {cost1:>14s} {cost32:>15s}")
    print()
    print("goals: b1/stream <= 1.1x, eigen/int8 b1 >= 4x, eigen/int8 b32 >= 6x; "
          "stream is the weight bytes of that precision")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
