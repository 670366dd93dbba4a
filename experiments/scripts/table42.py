#!/usr/bin/env python3
"""Table 4.2 of the thesis with `mrsim plan`: the nine terminal time/angle
cases (t_d in {20, 25, 30} s, gamma_d in {0, 45, 90} deg) on the urban13
arena with Table 4.1 parameters, over several seeds, next to the thesis's
values. Prints a Markdown table of medians (and the worst |t_err|).

usage: table42.py [--mrsim build/mrsim] [--seeds 5]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

THESIS = {  # (t_d, gamma_d) -> (|t_err|, sum|gamma_err| as printed, J)
    (20, 0): (3.6780e-05, 3.2250, 3.2251), (25, 0): (0.0214, 1.8958, 3.8580), (30, 0): (4.8220e-04, 1.3912, 4.6457),
    (20, 45): (8.2665e-04, 7.1095, 9.5107), (25, 45): (2.1566e-05, 5.5934, 7.5441), (30, 45): (1.4634e-04, 5.4237, 10.5731),
    (20, 90): (1.2641e-04, 1.7506, 1.7508), (25, 90): (8.1267e-04, 1.6789, 2.1583), (30, 90): (0.0015, 3.4234, 3.4264),
}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mrsim", default=os.path.join(root, "build", "mrsim"))
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    base = json.load(open(os.path.join(root, "experiments", "problems", "urban13_min_time.json")))
    base.pop("reference_point", None)  # heading-aware default for terminal-angle problems
    print("| t_d [s] | gamma_d [deg] | median abs(t_err) [s] | worst abs(t_err) [s] | median sum abs(gamma_err) [deg] "
          "| median J | median plan [ms] | feasible | thesis abs(t_err) | thesis sum (I_A-weighted) | thesis J |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for g in (0, 45, 90):
            for td in (20, 25, 30):
                p = dict(base, arrival_time_s=td, arrival_heading_deg=g)
                path = os.path.join(tmp, "p.json")
                json.dump(p, open(path, "w"))
                rows = []
                for seed in range(1, args.seeds + 1):
                    out = subprocess.run([args.mrsim, "plan", path, "--seed", str(seed)], check=True,
                                         capture_output=True, text=True).stdout
                    rows.append(json.loads(out))
                terr = [abs(r["t_err_s"]) for r in rows]
                th = THESIS[(td, g)]
                print(f"| {td} | {g} | {statistics.median(terr):.4f} | {max(terr):.4f} "
                      f"| {statistics.median(r['gamma_err_sum_deg'] for r in rows):.3f} "
                      f"| {statistics.median(r['cost'] for r in rows):.4f} "
                      f"| {statistics.median(r['plan_time_ms'] for r in rows):.1f} "
                      f"| {sum(r['feasible'] for r in rows)}/{len(rows)} "
                      f"| {th[0]:.4g} | {th[1]:.4f} | {th[2]:.4f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
