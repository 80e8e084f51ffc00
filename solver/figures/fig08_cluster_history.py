"""Fig. 8: the most massive progenitor of the cluster from z = 3 to z = 0 for the six schemes: its
M200 (top, log), the mean magnetic energy density inside r200, eps_mag (centre, log, erg/cm^3) and
the mean divergence error <log10(h_G |div B| / |B|)> of its gas inside r200 in the paper's
convention (h_G = 2h; bottom, linear, a dotted line where h_G |div B| equals |B|), against x =
log10(1 + z) from 0.6 (z = 3) on the left to 0 (z = 0) on the right, i.e. time running left to
right, with z on the top axis. Outputs where no progenitor was found (NaN rows) are gaps in the
lines."""
import matplotlib.pyplot as plt
import numpy as np

from ..analysis import divb_error_paper
from . import MEAN_EPS_B_PAPER, save
from .cluster_maps import log_y, read_tables, scheme_label, scheme_style

X_RANGE = (np.log10(1.0 + 3.0), 0.0)  # the paper's axis: z = 3 -> 0
Z_TICKS = [3, 2, 1, 0.5, 0]


def _gappy(y, log):
    """y as floats with NaN where it cannot be drawn (a break in the line)."""
    y = np.asarray(y, float)
    bad = ~np.isfinite(y) | ((y <= 0) if log else False)
    return np.where(bad, np.nan, y)


def plot(histories, out):
    """histories: cosmo/standard/{scheme}/history.csv per scheme (any order; drawn in Table 1
    order). Returns the (closed) figure."""
    tables = read_tables(histories)
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(6.5, 9.5), sharex=True,
                                  constrained_layout=True)
    for key, df in tables:
        df = df.sort_values("log1pz", ascending=False)
        x = np.asarray(df["log1pz"], float)
        style = dict(marker="o", ms=2.5, label=scheme_label(key), **scheme_style(key))
        a.plot(x, _gappy(df["m200_msun"], True), **style)
        b.plot(x, _gappy(df["emag_erg_cm3"], True), **style)
        c.plot(x, _gappy(divb_error_paper(df["mean_log_divb_error"]), False), **style)
    log_y(a)
    a.set_ylabel(r"$M_{200}$ [M$_\odot$]")
    log_y(b)
    b.set_ylabel(r"$\varepsilon_{\rm mag}(<r_{200})$ [erg cm$^{-3}$]")
    c.axhline(0.0, color="0.5", lw=0.8, ls=":", zorder=0)
    c.set_ylabel(MEAN_EPS_B_PAPER + r"$(<r_{200})$")
    c.set_xlim(*X_RANGE)
    c.set_xlabel(r"$\log_{10}(1 + z)$")
    top = a.secondary_xaxis("top", functions=(lambda x: 10.0 ** np.asarray(x) - 1.0,
                                              lambda z: np.log10(np.clip(1.0 + np.asarray(z),
                                                                         1e-3, None))))
    top.set_xticks(Z_TICKS)
    top.set_xticklabels([f"{z:g}" for z in Z_TICKS])
    top.set_xlabel(r"$z$")
    if tables:
        a.legend(fontsize=8, ncol=2, loc="best")
    a.set_title("Most massive progenitor of the cluster, standard resolution", fontsize=10)
    save(fig, out)
    plt.close(fig)
    return fig
