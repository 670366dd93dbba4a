#!/usr/bin/env python3
"""Baseline behaviour policies of the engagement mission (thesis Sect. 5.5):
mean survival rate, destruction rate and their sum per policy with 95 %
intervals, from `mrsim exp engagement-baselines`.

usage: engagement_baselines.py RESULTS.csv OUT.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def mean_ci(xs):
    n = len(xs)
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else 0.0
    return m, 1.96 * sd / math.sqrt(n)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1])))
    policies = []
    for r in rows:
        if r["policy"] not in policies:
            policies.append(r["policy"])
    keys = [("survival_rate", "survival"), ("destruction_rate", "destruction"), ("sum", "sum")]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    width = 0.26
    for k, (key, label) in enumerate(keys):
        ms, cis = [], []
        for p in policies:
            m, ci = mean_ci([float(r[key]) for r in rows if r["policy"] == p])
            ms.append(m)
            cis.append(ci)
        xs = [i + (k - 1) * width for i in range(len(policies))]
        ax.bar(xs, ms, width, yerr=cis, capsize=3, label=label)
    ax.set_xticks(range(len(policies)))
    ax.set_xticklabels(policies)
    n = len(rows) // max(1, len(policies))
    ax.set_title(f"Engagement baselines on {n} generated scenarios (95 % intervals)")
    ax.set_ylabel("rate")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
