#!/usr/bin/env python3
"""Planner arena (`mrsim exp planner-arena`): one box plot per measure, one
box per planner, over the problems where the measure exists (a checked plan,
an arrival); the x labels give each planner's successes (checked plan,
arrival, no collision) out of its problems.

usage: planner_arena.py RESULTS.csv OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MEASURES = [
    ("plan_time_ms", "plan time [ms]", True),
    ("planned_length_m", "planned length [m]", False),
    ("planned_t_err_abs_s", "planned |t_err| [s]", False),
    ("executed_t_err_abs_s", "executed |t_err| [s]", False),
    ("planned_heading_err_deg", "planned heading error [deg]", False),
    ("executed_heading_err_deg", "executed heading error [deg]", False),
    ("collisions", "collisions", False),
    ("min_clearance_m", "min clearance [m]", False),
]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    planners = []
    for r in rows:
        if r["planner"] not in planners:
            planners.append(r["planner"])
    labels = []
    for p in planners:
        mine = [r for r in rows if r["planner"] == p]
        ok = sum(int(r["success"]) for r in mine)
        labels.append(f"{p}\n{ok}/{len(mine)}")
    fig, axes = plt.subplots(2, 4, figsize=(17, 8))
    for ax, (key, title, log) in zip(axes.flat, MEASURES):
        data = [[float(r[key]) for r in rows if r["planner"] == p and r[key] != ""] for p in planners]
        # An empty box list breaks boxplot: plot a NaN placeholder instead.
        ax.boxplot([d if d else [float("nan")] for d in data], showfliers=True)
        ax.set_xticks(range(1, len(planners) + 1))
        ax.set_xticklabels(labels, fontsize=8)
        ax.set_title(title, fontsize=10)
        if log:
            ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
    worlds = len({r["world_seed"] for r in rows})
    problems = len({(r["world_seed"], r["seed"]) for r in rows})
    fig.suptitle(f"planner arena: {worlds} worlds, {problems} problems, plans executed in "
                 f"physics (x labels: successes / problems)")
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
