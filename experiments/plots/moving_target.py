#!/usr/bin/env python3
"""Plots of `mrsim exp moving-target` from its CSV files (the source of truth).

usage: moving_target.py DIR
Writes DIR/fig4_7_velocities.png (measured tangential and angular velocity
of every robot over time, Fig. 4.7) and DIR/trajectories.png (paths of the
robots and of the target, top-down).
"""
import json
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import finish, plt, rows  # noqa: E402


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    summary = json.load(open(os.path.join(out, "summary.json")))
    colors = ["tab:red", "tab:green", "tab:blue", "tab:purple", "tab:orange"]
    vel = defaultdict(list)
    for r in rows(os.path.join(out, "velocities.csv")):
        vel[r["robot"]].append((float(r["t"]), float(r["v"]), float(r["w"])))
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.4, 6), sharex=True)
    for i, (name, s) in enumerate(sorted(vel.items())):
        c = colors[i % len(colors)]
        a1.plot([p[0] for p in s], [p[1] for p in s], color=c, lw=1.2, label=name)
        a2.plot([p[0] for p in s], [p[2] for p in s], color=c, lw=1.2, label=name)
    for r, c in zip(summary["robots"], colors):
        if r["arrival_time_s"] is not None:
            for a in (a1, a2):
                a.axvline(r["arrival_time_s"], color=c, ls=":", lw=0.8)
    a1.set_ylabel("v [m/s]")
    a1.set_title("Fig. 4.7 (a): tangential velocity (dotted: arrival)")
    a2.set_ylabel("w [rad/s]")
    a2.set_xlabel("t [s]")
    a2.set_title("Fig. 4.7 (b): angular velocity")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4_7_velocities.png"), dpi=120)
    plt.close(fig)

    traj = defaultdict(list)
    target = []
    for r in rows(os.path.join(out, "trajectory.csv")):
        traj[r["robot"]].append((float(r["x"]), float(r["y"])))
        if r["robot"] == "ugv1":
            target.append((float(r["target_x"]), float(r["target_y"])))
    fig, ax = plt.subplots(figsize=(6.5, 6.5))
    for i, (name, s) in enumerate(sorted(traj.items())):
        ax.plot([p[0] for p in s], [p[1] for p in s], color=colors[i % len(colors)], lw=1.4, label=name)
        ax.plot([s[-1][0]], [s[-1][1]], "o", color=colors[i % len(colors)])
    ax.plot([p[0] for p in target], [p[1] for p in target], "k--", lw=1.2, label="target")
    ax.plot([target[-1][0]], [target[-1][1]], "kD")
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    finish(fig, ax, os.path.join(out, "trajectories.png"), "x [m]", "y [m]", "Robots and moving target")
    return 0


if __name__ == "__main__":
    sys.exit(main())
