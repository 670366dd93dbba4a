#!/usr/bin/env python3
"""Line and branch coverage per module from a gcovr --json-summary file.

A module is the top-level folder of a source file (planners, sim, render,
experiments; planners/team counts as planners). Prints one row per module
and the files of each module below 90 % line coverage.
"""
import json
import sys
from collections import defaultdict


def main(path):
    data = json.load(open(path))
    mods = defaultdict(lambda: [0, 0, 0, 0])
    low = defaultdict(list)
    for f in data["files"]:
        name = f["filename"]
        mod = name.split("/", 1)[0]
        m = mods[mod]
        m[0] += f["line_covered"]
        m[1] += f["line_total"]
        m[2] += f["branch_covered"]
        m[3] += f["branch_total"]
        if f["line_total"] and f["line_covered"] < 0.9 * f["line_total"]:
            low[mod].append((100.0 * f["line_covered"] / f["line_total"], name))
    pct = lambda a, b: f"{100.0 * a / b:5.1f} %" if b else "   -  "
    print(f"{'module':<12} {'lines':>18} {'branches':>20}")
    for mod in sorted(mods):
        lc, lt, bc, bt = mods[mod]
        print(f"{mod:<12} {pct(lc, lt)} ({lc:>5}/{lt:<5}) {pct(bc, bt)} ({bc:>6}/{bt:<6})")
    for mod in sorted(low):
        for p, name in sorted(low[mod]):
            print(f"  below 90 % of lines: {name} {p:.1f} %")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build-coverage/coverage/summary.json")
