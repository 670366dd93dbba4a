#!/usr/bin/env python3
"""Options of every robot against the SMDP step on one held-out scenario
under the learned policy (thesis Fig. 5.10), from options_heldout0.csv
(option 1..5, 0 once the robot is destroyed).

usage: marl_options.py OPTIONS.csv OUT.png
"""
import sys

from marl_common import plt, read_rows, save

NAMES = ["destroyed", "engagement", "concealment", "move to target", "move to goal", "standby"]


def plot(path, out):
    r = read_rows("marl_options.py", path, "SMDP steps")
    robots = [c for c in r[0] if c.startswith("robot")]
    steps = [int(x["step"]) for x in r]
    fig, axes = plt.subplots(len(robots), 1, figsize=(8, 1.3 * len(robots) + 0.6), sharex=True, squeeze=False)
    for ax, c in zip(axes[:, 0], robots):
        ax.step(steps, [int(x[c]) for x in r], where="post", lw=1.5)
        ax.set_ylim(-0.5, 5.5)
        ax.set_yticks(range(6))
        ax.set_yticklabels(NAMES, fontsize=6)
        ax.set_ylabel(c.replace("robot", "robot "), fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("SMDP step k")
    save(fig, None, out)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    plot(sys.argv[1], sys.argv[2])


if __name__ == "__main__":
    main()
