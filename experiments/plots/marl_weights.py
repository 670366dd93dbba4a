#!/usr/bin/env python3
"""Weights of `mrsim exp marl` against the SMDP step (thesis Fig. 5.2):
phi_6 .. phi_10 of every robot (weights.csv), one panel per robot type, the
robots of a type in one colour each, so that same-type robots that learn
alike lie on top of each other.

usage: marl_weights.py WEIGHTS.csv OUT.png
"""
import re
import sys

from marl_common import plt, read_rows, save


def plot(path, out):
    r = read_rows("marl_weights.py", path, "SMDP steps")
    cols = [c for c in r[0] if re.fullmatch(r"r\d+_phi\d+", c)]
    robots = sorted({int(c[1:c.index("_")]) for c in cols})
    weights = sorted({int(c[c.index("phi") + 3:]) for c in cols})
    steps = [int(x["step"]) for x in r]
    fig, axes = plt.subplots(1, len(weights), figsize=(3.2 * len(weights), 3.6), sharex=True)
    styles = ["-", "--", ":", "-."]
    for ax, k in zip(axes, weights):
        for j, i in enumerate(robots):
            ys = [float(x[f"r{i}_phi{k}"]) for x in r]
            ax.plot(steps, ys, styles[j % len(styles)], color=f"C{j // 2}", lw=1, label=f"robot {i}")
        ax.set(title=f"$\\varphi_{{{k}}}$", xlabel="SMDP step k")
        ax.grid(alpha=0.3)
    save(fig, axes[0], out)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    plot(sys.argv[1], sys.argv[2])


if __name__ == "__main__":
    main()
