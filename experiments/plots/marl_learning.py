#!/usr/bin/env python3
"""Learning curves of `mrsim exp marl` (thesis Fig. 5.1): survival rate,
destruction rate and their sum per training episode, with a moving average.
With several learning.csv files (e.g. --batch 1 and --batch 2 runs) their
moving averages are drawn side by side, labelled by the batch size.

usage: marl_learning.py OUT.png LEARNING.csv [MORE_LEARNING.csv ...]
"""
import sys

from marl_common import plt, read_rows, save


def moving_average(xs, w):
    out, acc = [], 0.0
    for i, x in enumerate(xs):
        acc += x
        if i >= w:
            acc -= xs[i - w]
        out.append(acc / min(i + 1, w))
    return out


def plot(out, paths):
    runs = []
    for path in paths:
        runs.append((path, read_rows("marl_learning.py", path, "episodes")))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharex=True)
    for ax, (key, label) in zip(axes, [("survival_rate", "(a) survival rate"),
                                       ("destruction_rate", "(b) destruction rate"), ("sum", "(c) sum")]):
        for path, r in runs:
            ep = [int(x["episode"]) for x in r]
            ys = [float(x[key]) for x in r]
            w = max(1, len(r) // 20)
            name = "batch " + r[0].get("batch", "1") if len(runs) > 1 else "moving average"
            if len(runs) == 1:
                ax.plot(ep, ys, ".", ms=2, alpha=0.4, label="episode")
            ax.plot(ep, moving_average(ys, w), "-", lw=2, label=f"{name} ({w} episodes)")
        ax.set(title=label, xlabel="episode")
        ax.grid(alpha=0.3)
    save(fig, axes[0], out)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    plot(sys.argv[1], sys.argv[2:])


if __name__ == "__main__":
    main()
