#!/usr/bin/env python3
"""Plots of `mrsim exp vmcpso-table` from its CSV files (the source of truth).

usage: vmcpso_table.py DIR PROBLEM.json
Writes DIR/fig4_4c_pbest.png (pBest of every particle over the iterations,
one case), DIR/fig4_4d_gbest.png (gBest over the iterations, every case) and
DIR/executed_paths.png (the nine executed paths over the arena, seed 1).
"""
import json
import math
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_common import finish, plt, rows  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    out, problem = sys.argv[1], sys.argv[2]
    prob = json.load(open(problem))
    results = rows(os.path.join(out, "results.csv"))
    label = {r["case"]: f"t_d={float(r['t_d_s']):g} s, γ_d={float(r['gamma_d_deg']):g}°" for r in results}

    # Fig. 4.4 (c): pBest per particle.
    parts = rows(os.path.join(out, "particles.csv"))
    if parts:
        series = defaultdict(list)
        for r in parts:
            series[int(r["particle"])].append((int(r["iteration"]), float(r["pbest"])))
        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        for s in series.values():
            ax.plot([p[0] for p in s], [p[1] for p in s], lw=0.5, alpha=0.6)
        finish(fig, ax, os.path.join(out, "fig4_4c_pbest.png"), "iteration", "J_pBest per particle (4.31)",
               "Fig. 4.4 (c): pBest costs, t_d = 25 s, γ_d = 45°, seed 1", log=True)

    # Fig. 4.4 (d): gBest per case (seed 1).
    conv = defaultdict(list)
    for r in rows(os.path.join(out, "convergence.csv")):
        if r["seed"] == "1":
            conv[r["case"]].append((int(r["iteration"]), float(r["gbest"])))
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for case, s in sorted(conv.items(), key=lambda kv: int(kv[0])):
        ax.plot([p[0] for p in s], [p[1] for p in s], lw=1.2, label=label.get(case, case))
    finish(fig, ax, os.path.join(out, "fig4_4d_gbest.png"), "iteration", "J_gBest (4.31)",
           "Fig. 4.4 (d): gBest cost per case, seed 1", log=True, legend=True)

    # Executed paths over the arena.
    paths = defaultdict(list)
    for r in rows(os.path.join(out, "paths.csv")):
        if r["seed"] == "1":
            paths[r["case"]].append((float(r["x"]), float(r["y"]), float(r["x_d"]), float(r["y_d"])))
    fig, ax = plt.subplots(figsize=(7, 7))
    for o in prob.get("obstacles", []):
        (cx, cy), rad = o["center"], o["radius"]
        ax.add_patch(plt.Rectangle((cx - 0.07, cy - 0.07), 0.14, 0.14, color="0.55"))
        ax.add_patch(plt.Circle((cx, cy), rad, fill=False, ls="--", lw=0.7, color="0.4"))
    cmap = plt.get_cmap("tab10")
    for i, (case, s) in enumerate(sorted(paths.items(), key=lambda kv: int(kv[0]))):
        c = cmap(i % 10)
        ax.plot([p[2] for p in s], [p[3] for p in s], ls=":", lw=0.8, color=c)
        ax.plot([p[0] for p in s], [p[1] for p in s], lw=1.4, color=c, label=label.get(case, case))
    sx, sy = prob["start"]
    gx, gy = prob["goal"]
    ax.plot([sx], [sy], "ks", ms=6)
    ax.plot([gx], [gy], "k*", ms=12)
    for g in (0, 45, 90):
        ax.annotate("", xy=(gx, gy), xytext=(gx - 0.12 * math.cos(math.radians(g)), gy - 0.12 * math.sin(math.radians(g))),
                    arrowprops=dict(arrowstyle="->", color="k", lw=0.8))
    ax.set_xlim(-1, 1)
    ax.set_ylim(-1, 1)
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="lower right")
    finish(fig, ax, os.path.join(out, "executed_paths.png"), "x [m]", "y [m]",
           "Executed paths (solid) and plans (dotted), Table 4.2 cases, seed 1")
    return 0


if __name__ == "__main__":
    sys.exit(main())
