#!/usr/bin/env python3
"""Pairs Google Benchmark results whose names differ only in their last part
(`parity_star/shadelab` beside `parity_star/opencv`) and prints median CPU times and ratios.

Usage: bench --benchmark_repetitions=5 --benchmark_out=out.json --benchmark_out_format=json
       bench/pair_ratios.py out.json [baseline=opencv]

Benchmarks registered with UseRealTime() (the renderer's: llvmpipe draws on threads of its own,
so the main thread's CPU time says little) carry a `/real_time` suffix: it is dropped for the
pairing and their ratio is taken on wall time (marked "wall"); the others on CPU time.
"""
import json
import sys
from collections import defaultdict


def main() -> None:
    data = json.load(open(sys.argv[1]))
    baseline = sys.argv[2] if len(sys.argv) > 2 else "opencv"
    medians = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        name = b.get("run_name", b["name"])
        wall = name.endswith("/real_time")
        if wall:
            name = name[: -len("/real_time")]
        medians[name] = (b["cpu_time"], b["real_time"], b.get("time_unit", "ns"), wall)
    groups = defaultdict(dict)
    for name, t in medians.items():
        head, _, last = name.rpartition("/")
        groups[head][last] = t
    print(f"{'workload':32} {'variant':10} {'cpu median':>12} {'wall median':>12} {'vs ' + baseline:>10}")
    for head in sorted(groups):
        g = groups[head]
        base = g.get(baseline)
        for last, (cpu, real, unit, wall) in sorted(g.items()):
            ratio = ""
            if base and last != baseline:
                ratio = f"{real / base[1]:.2f}x wall" if wall else f"{cpu / base[0]:.2f}x"
            print(f"{head:32} {last:10} {cpu:9.2f} {unit:2} {real:9.2f} {unit:2} {ratio:>10}")


if __name__ == "__main__":
    main()
