"""Shared helpers of the experiment plot scripts (matplotlib, Agg backend)."""
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (re-exported)


def rows(path):
    """A CSV file as a list of dicts (header row = keys)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def finish(fig, ax, path, xlabel, ylabel, title, log=False, legend=False):
    """Labels, grid (and log y, legend), then saves and closes the figure."""
    if log:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if legend:
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
