"""Figures: one module per figure, each with ``plot(**tables, out)`` reading only CSV tables."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

# the divergence error in the paper's convention (solver.analysis.divb_error_paper: h_G = 2h)
EPS_B_PAPER = r"$\epsilon_B = \log_{10}(h_{\rm G}\,|\nabla\cdot B|/|B|)$, $h_{\rm G} = 2h$"
MEAN_EPS_B_PAPER = r"$\langle\log_{10}(h_{\rm G}\,|\nabla\cdot B|/|B|)\rangle$"


def log_ticks(axis, subs=(1.0, 2.0, 5.0)):
    """Major ticks of a log ``axis`` (ax.xaxis or ax.yaxis) at subs x 10^k, labelled as plain
    numbers (0.2, 0.5, 1, 2, 5, 10, ...), and no minor tick labels (they collide over less than
    a couple of decades)."""
    from matplotlib.ticker import LogLocator, NullFormatter, StrMethodFormatter
    axis.set_major_locator(LogLocator(subs=subs))
    axis.set_major_formatter(StrMethodFormatter("{x:g}"))
    axis.set_minor_formatter(NullFormatter())


def save(fig, out):
    """Write ``fig`` to the PDF ``out`` and a PNG beside it (200 dpi)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out)
    fig.savefig(out.with_suffix(".png"), dpi=200)
