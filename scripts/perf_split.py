#!/usr/bin/env python3
"""Splits a perf profile of the recogniser nodelet's process into the parts of a frame.

    perf record -F 499 --call-graph dwarf,16384 -p <manager pid> -o perf.data -- sleep 10
    scripts/perf_split.py perf.data

Each sample goes to the innermost frame of its call stack that names a part (features, grid
histograms, input bank, ...); what only the recogniser's step() names is the loop's own work (its
matrix products, fusion and read-out). Prints the share of the samples per part, largest first.
Needs call graphs (dwarf: Debian's libraries have no frame pointers).
"""
import collections
import subprocess
import sys

PARTS = [  # (part, substrings of a frame's symbol); the innermost matching frame decides
    ("features (computeFeatures)", ["computeFeatures"]),
    ("mask applied to the maps (back-projection)", ["(anonymous namespace)::masked", "maskedMaps"]),
    ("grid histograms (sampleGrid)", ["sampleGrid", "recursiveGridHistograms"]),
    ("loop: shape correlations (InputBank::correlate, weightedWindows)", ["InputBank::correlate", "InputBank::weightedWindows"]),
    ("input bank (InputBank: made per grid; the windows as matrix rows)", ["InputBank::"]),
    ("precise read-out (refinePosition)", ["refinePosition"]),
    ("fields and neurons (dynamics)", ["TwoLayerField::", "Field::step", "NeuronAssembly::", "Field::lateral"]),
    ("memory bank (MemoryBank::update)", ["MemoryBank::update"]),
    ("learning a view", ["Memory::learn"]),
    ("message deserialisation", ["deserialize", "MessageDeserializer"]),
    ("publishing (recognition, markers, debug images)", ["RecognizerRos::publish"]),
    ("table input, tracker", ["TableInput::", "StateTracker::"]),
    ("loop: step()'s own work (matrix products, fusion, read-out)", ["Recognizer::step"]),
    ("image callback, the rest (checks, locks)", ["RecognizerRos::processImage", "RecognizerRos::imageCallback"]),
    ("ROS transport (poll, TCP receive)", ["PollManager", "TransportTCP", "PollSet", "Connection::"]),
    ("other callbacks (diagnostics, timers, services)", ["CallbackQueue", "diagnostic"]),
]
OTHER = "other (kernel, threads waiting, libraries)"


def split(path):
    out = subprocess.run(["perf", "script", "-i", path, "-F", "comm,tid,ip,sym"], capture_output=True,
                         text=True, check=True).stdout
    counts = collections.Counter()
    total = 0
    for block in out.split("\n\n"):
        lines = [l.strip() for l in block.strip().split("\n")]
        if len(lines) < 2:
            continue
        total += 1
        frames = [l.split(" ", 1)[-1] for l in lines[1:] if l]  # "address symbol", leaf first
        part = OTHER
        for f in frames:
            hit = next((name for name, keys in PARTS if any(k in f for k in keys)), None)
            if hit:
                part = hit
                break
        counts[part] += 1
    return counts, total


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: perf_split.py perf.data")
    counts, total = split(sys.argv[1])
    if total == 0:
        sys.exit("perf_split.py: no samples with call stacks in " + sys.argv[1])
    for part, n in counts.most_common():
        print(f"{100.0 * n / total:6.1f} %  {part}")
    print(f"{total} samples")


if __name__ == "__main__":
    main()
