#!/usr/bin/env python3
"""Learning curves of `mrsim exp marl` (thesis Fig. 5.1): survival rate,
destruction rate and their sum per training episode, with a moving average.

usage: marl_learning.py LEARNING.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def moving_average(xs, w):
    out, acc = [], 0.0
    for i, x in enumerate(xs):
        acc += x
        if i >= w:
            acc -= xs[i - w]
        out.append(acc / min(i + 1, w))
    return out


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    if not rows:
        sys.exit("marl_learning.py: no episodes in " + sys.argv[1])
    ep = [int(r["episode"]) for r in rows]
    w = max(1, len(rows) // 20)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharex=True)
    for ax, (key, label) in zip(axes, [("survival_rate", "survival rate"), ("destruction_rate", "destruction rate"),
                                       ("sum", "sum")]):
        ys = [float(r[key]) for r in rows]
        ax.plot(ep, ys, ".", ms=2, alpha=0.4, label="episode")
        ax.plot(ep, moving_average(ys, w), "-", lw=2, label=f"moving average ({w})")
        ax.set_title(label)
        ax.set_xlabel("episode")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
