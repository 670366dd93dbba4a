"""Shared helpers of the `mrsim exp marl` plot scripts."""
import sys

from plot_common import plt, rows


def read_rows(script, path, what):
    """The rows of a CSV file; exits naming the file when it has none."""
    r = rows(path)
    if not r:
        sys.exit(f"{script}: no {what} in {path}")
    return r


def save(fig, legend_ax, path):
    """A small legend on legend_ax (None: no legend), a tight layout, then
    saves the figure."""
    if legend_ax is not None:
        legend_ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
