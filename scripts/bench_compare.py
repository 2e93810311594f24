#!/usr/bin/env python3
"""Compares Google Benchmark JSON files of two builds run back to back (make bench-core's --benchmark_out):

    scripts/bench_compare.py BASE.json[,BASE2.json...] NEW.json[,NEW2.json...]

For every benchmark both sides ran: the median over all repetitions and files of the CPU time and of the
wall time [ms], and the ratio new / base of each. On a shared machine the CPU time is the steadier of the
two (the wall time includes waiting for a core)."""
import json
import statistics
import sys


def load(arg):
    runs = {}
    for path in arg.split(","):
        with open(path) as f:
            data = json.load(f)
        for b in data["benchmarks"]:
            if b.get("run_type") == "aggregate" or b["name"].endswith(("_BigO", "_RMS")):
                continue
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
            r = runs.setdefault(b.get("run_name", b["name"]), ([], []))
            r[0].append(b["cpu_time"] * scale)
            r[1].append(b["real_time"] * scale)
    return runs


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    base, new = load(sys.argv[1]), load(sys.argv[2])
    print("| benchmark | base CPU ms | new CPU ms | new/base CPU | base wall ms | new wall ms | new/base wall |")
    print("|---|---|---|---|---|---|---|")
    for name in list(base) + [n for n in new if n not in base]:
        if name not in base or name not in new:
            side = base.get(name) or new.get(name)
            which = "base" if name in base else "new"
            print(f"| {name} ({which} only) | | {statistics.median(side[0]):.3f} | | | {statistics.median(side[1]):.3f} | |")
            continue
        bc, bw = (statistics.median(v) for v in base[name])
        nc, nw = (statistics.median(v) for v in new[name])
        print(f"| {name} | {bc:.3f} | {nc:.3f} | {nc / bc:.2f} | {bw:.3f} | {nw:.3f} | {nw / bw:.2f} |")


if __name__ == "__main__":
    main()
