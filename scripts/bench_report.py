#!/usr/bin/python3
"""The benchmark report: tables and plots of what `make bench` measured.

    scripts/bench_report.py OUT_DIR

Reads, where present (a missing input leaves its section out, saying so):
  OUT_DIR/bench.json                       Google Benchmark of the core (bench_recognizer)
  OUT_DIR/bench_node_<N>.txt               make bench-node output, N iterations per frame
  OUT_DIR/coil/<protocol>/summary_<mode>.json, OUT_DIR/sim/<protocol>/summary_<mode>.json
                                           evaluate's last line, mode dynamic, feedforward or find
Writes OUT_DIR/report/report.md and its PNG plots beside it.
"""
import json
import pathlib
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's figures (Faubel and Schoener, objects 1-30 of COIL-100 and their robot scenes).
PAPER = {
    "clean2": {"recognized": 0.85},
    "clean4": {"recognized": 0.94},
    "robot9 (sim)": {"recognized": 0.90},
    "pairs (sim)": {"recognized": 0.76, "pose_ok": 0.72},
    "pairs": {"recognized": 0.76, "pose_ok": 0.72},
}
TARGETS = {  # the loop's targets on COIL
    "clean2": {"recognized": 0.97},
    "clean4": {"recognized": 0.99},
    "placed": {"recognized": 0.99, "pose_ok": 0.95},
    "clutter": {"recognized": 0.90, "pose_ok": 0.85},
    "pairs": {"recognized": 0.95, "pose_ok": 0.90},
}
MODES = ("dynamic", "feedforward", "find")  # find: told which object to look for (top-down)


def load_json(path):
    try:
        text = path.read_text().strip()
        return json.loads(text) if text else None
    except (OSError, json.JSONDecodeError):
        return None


def pct(v):
    return "" if v is None else f"{100 * v:.1f} %"


def table(header, rows):
    """A Markdown table: the header's cells, then one line per row of cells."""
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + \
        ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]


def evaluations(out):
    """[(set name, {mode: summary})] for the COIL protocols and the rendered sets."""
    rows = []
    for root, names, suffix in ((out / "coil", ("clean2", "clean4", "placed", "clutter", "pairs", "scaled"), ""),
                                (out / "sim", ("robot9", "pairs", "clutter9"), " (sim)")):
        for name in names:
            found = {m: load_json(root / name / f"summary_{m}.json") for m in MODES}
            if name in ("robot9", "pairs") and suffix and found["dynamic"] is None:
                found["dynamic"] = load_json(root / name / "summary.json")  # make eval-sim's name
            if any(found.values()):
                rows.append((name + suffix, found))
    return rows


def benchmarks(out):
    data = load_json(out / "bench.json")
    if not data:
        return {}
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    result = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" or "_BigO" in b["name"] or "_RMS" in b["name"]:
            continue
        result[b["name"]] = b["real_time"] * scale.get(b.get("time_unit", "ns"), 1e-6)
    return result


def node_latency(out):
    rows = []
    for f in sorted(out.glob("bench_node_*.txt")):
        text = f.read_text()
        m = re.search(r"median ([\d.]+) ms\s+p99 ([\d.]+) ms", text)
        fps = re.search(r"sustained ([\d.]+) frames/s", text)
        it = re.search(r"([\d.]+) iterations per frame", text)
        if m:
            rows.append({"iterations": it.group(1) if it else f.stem.split("_")[-1], "median": float(m.group(1)),
                         "p99": float(m.group(2)), "fps": float(fps.group(1)) if fps else None})
    return rows


def plot_recognition(rows, path):
    names = [n for n, _ in rows]
    x = range(len(names))
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), sharey=True)
    for ax, key, title in ((axes[0], "recognized", "recognised"), (axes[1], "pose_ok", "pose right")):
        for k, (mode, colour) in enumerate((("dynamic", "tab:blue"), ("feedforward", "tab:gray"), ("find", "tab:orange"))):
            vals = [(f.get(mode) or {}).get(key, 0.0) for _, f in rows]
            ax.bar([i + (k - 1) * 0.27 for i in x], vals, 0.27, label=mode, color=colour)
        for i, n in enumerate(names):
            if key in PAPER.get(n, {}):
                ax.plot([i - 0.4, i + 0.4], [PAPER[n][key]] * 2, color="tab:red", lw=2,
                        label="paper" if i == next(j for j, m in enumerate(names) if key in PAPER.get(m, {})) else None)
            if key in TARGETS.get(n, {}):
                ax.plot([i - 0.4, i + 0.4], [TARGETS[n][key]] * 2, color="tab:green", lw=1.5, ls="--",
                        label="target" if i == next(j for j, m in enumerate(names) if key in TARGETS.get(m, {})) else None)
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, rotation=20)
        ax.set_ylim(0, 1.05)
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_views(bench, path):
    series = {}
    for name, ms in bench.items():
        m = re.match(r"BM_(Iteration\w+)/(\d+)$", name)
        if m:
            series.setdefault(m.group(1), []).append((int(m.group(2)), ms))
    if not series:
        return False
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for label, pts in sorted(series.items()):
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label.replace("Iteration", "iteration, "))
    ax.axhline(3.0, color="tab:green", ls="--", lw=1, label="target at 30 views (same frame)")
    ax.set_xscale("log")
    ax.set_xlabel("learned views")
    ax.set_ylabel("ms per iteration (one core)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return True


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out")
    report = out / "report"
    report.mkdir(parents=True, exist_ok=True)
    lines = ["# neurodyn benchmark report", "",
             "Written by `make bench` (scripts/bench_report.py). Figures on the shared 2-core machine; "
             "benchmarks on one core. Recognition: fractions of the tests; pose right = within 10 px and 15 degrees.", ""]

    rows = evaluations(out)
    lines += ["## Recognition", ""]
    if rows:
        cells = []
        for name, found in rows:
            for mode in MODES:
                d = found.get(mode)
                if not d:
                    continue
                paper = ", ".join(f"{k.replace('_ok', '')} {pct(v)}" for k, v in PAPER.get(name, {}).items())
                target = ", ".join(f"{k.replace('_ok', '')} {pct(v)}" for k, v in TARGETS.get(name, {}).items())
                cells.append([name, mode, d['tests'], pct(d['recognized']), pct(d['pose_ok']),
                              f"{d['median_iterations']:.0f}", f"{d['ms_per_image']:.1f}",
                              paper if mode == 'dynamic' else '', target if mode == 'dynamic' else ''])
        lines += table(["set", "mode", "tests", "recognised", "pose right", "median iterations", "ms per image",
                        "paper", "target"], cells)
        plot_recognition(rows, report / "recognition.png")
        lines += ["", "![recognition](recognition.png)", ""]
    else:
        lines += ["(no evaluation found: run make eval-coil and make eval-sim)", ""]

    bench = benchmarks(out)
    lines += ["## The core on one core (Google Benchmark, 640 x 480 frames)", ""]
    if bench:
        lines += table(["benchmark", "ms"], [[name, f"{ms:.2f}"] for name, ms in bench.items()])
        if plot_views(bench, report / "views.png"):
            lines += ["", "![time per iteration against learned views](views.png)", ""]
        lines += ["Targets: features within 5 ms, one iteration within 3 ms at 30 views, growing no faster than",
                  "linearly. The paper: about 300 ms for features and correlations and 80 ms for the fields per",
                  "iteration on a 2.1 GHz Core Duo.", ""]
    else:
        lines += ["(out/bench.json not found)", ""]

    latency = node_latency(out)
    lines += ["## Node latency (image message to recognition message, 640 x 480, 30 views)", ""]
    if latency:
        lines += table(["iterations per frame", "median ms", "p99 ms", "frames/s"],
                       [[r['iterations'], f"{r['median']:.1f}", f"{r['p99']:.1f}", f"{r['fps'] or 0:.1f}"]
                        for r in latency])
        lines += ["", "Target: median under 10 ms on one core.", ""]
    else:
        lines += ["(no bench_node_*.txt found)", ""]

    (report / "report.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {report / 'report.md'}")


if __name__ == "__main__":
    main()
