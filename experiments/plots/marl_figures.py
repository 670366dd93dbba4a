#!/usr/bin/env python3
"""The three figures of `mrsim exp marl` in one go (one interpreter start):
fig5_1_learning.png (marl_learning.py), fig5_2_weights.png (marl_weights.py)
and fig5_10_options.png (marl_options.py) from the CSV files in DIR.

usage: marl_figures.py DIR
"""
import os
import sys

import marl_learning
import marl_options
import marl_weights


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    marl_learning.plot(os.path.join(d, "fig5_1_learning.png"), [os.path.join(d, "learning.csv")])
    marl_weights.plot(os.path.join(d, "weights.csv"), os.path.join(d, "fig5_2_weights.png"))
    marl_options.plot(os.path.join(d, "options_heldout0.csv"), os.path.join(d, "fig5_10_options.png"))


if __name__ == "__main__":
    main()
