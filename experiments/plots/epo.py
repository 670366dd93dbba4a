#!/usr/bin/env python3
"""Fig. 3.2 of the thesis from an `mrsim exp epo` run: team survivability of
every candidate scoring matrix per EPO iteration, the swarm mean and gBest.

usage: epo.py DIR   (reads DIR/survivability.csv and DIR/results.json,
                     writes DIR/epo_survivability.png)
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    rows = list(csv.DictReader(open(os.path.join(d, "survivability.csv"))))
    res = json.load(open(os.path.join(d, "results.json")))
    it = [int(r["iteration"]) for r in rows]
    sv = [100.0 * float(r["survivability"]) for r in rows]
    per = res["per_iteration"]
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.scatter(it, sv, s=12, c="0.55", label="candidate M (particles)")
    ax.plot([p["iteration"] for p in per], [100 * p["mean"] for p in per], "b-", label="swarm mean")
    ax.plot([p["iteration"] for p in per], [100 * p["gbest"] for p in per], "r-", label="gBest (training)")
    h = res["heldout"]
    for name, style in (("distance_only", "k--"), ("M_star", "r:")):
        ax.axhline(100 * h[name]["mean"], ls=style[1:], color=style[0], lw=1,
                   label="held-out %s %.1f %%" % (name.replace("_", " "), 100 * h[name]["mean"]))
    ax.set_xlabel("EPO iteration")
    ax.set_ylabel("team survivability N_s / N_u [%]")
    ax.set_ylim(0, 100)
    ax.set_title("EPO of the CBBA scoring matrix (%d particles x %d episodes)" % (res["particles"], res["episodes"]))
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "epo_survivability.png"), dpi=120)


if __name__ == "__main__":
    main()
