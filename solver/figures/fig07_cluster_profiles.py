"""Fig. 7: radial profiles of the galaxy cluster at z = 0 for the six schemes: the volume-weighted
mean magnetic field amplitude |B| (top), the mean applied resistivity eta (middle; the eta the
switches' artificial term applies, analysis.cluster.artificial_eta, the fixed eta of Constant;
schemes without resistivity, eta = 0, cannot be drawn on the log axis and are named above the panel
instead) and the mean divergence error <log10(h_G |div B| / |B|)> in the paper's convention (h_G =
2h; bottom, linear, a dotted line where h_G |div B| equals |B|), in logarithmic shells of radius
(kpc, log axis). Bins without gas are skipped; the dotted vertical line is r200."""
import matplotlib.pyplot as plt

from ..analysis import divb_error_paper
from . import MEAN_EPS_B_PAPER, save
from .cluster_maps import (finite, log_y, mark_r200, omitted_note, plot_eta, positive,
                           radius_axis, read_tables, scheme_label, scheme_style, sci)


def plot(profiles, out):
    """profiles: cosmo/standard/{scheme}/profiles.csv per scheme (any order; drawn in Table 1
    order). Returns the (closed) figure."""
    tables = read_tables(profiles)
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(6.5, 9.5), sharex=True,
                                  constrained_layout=True)
    for key, df in tables:
        style = dict(marker="o", ms=2.5, label=scheme_label(key), **scheme_style(key))
        a.plot(*positive(df["r_kpc"], df["B_gauss"]), **style)
        c.plot(*finite(df["r_kpc"], divb_error_paper(df["mean_log_divb_error"])), **style)
    log_y(a)
    a.set_ylabel(r"$|B|$ [G]")
    omitted = plot_eta(b, tables)
    if omitted:
        b.set_title(omitted_note(omitted), loc="left", fontsize=8)
    b.set_ylabel(r"$\eta$ [cm$^2$ s$^{-1}$]")
    c.axhline(0.0, color="0.5", lw=0.8, ls=":", zorder=0)
    c.set_ylabel(MEAN_EPS_B_PAPER)
    radius_axis(c, tables)
    mark_r200([a, b, c], tables)
    if tables:
        a.legend(fontsize=8, ncol=2, loc="best")
        m200 = tables[0][1]["m200_msun"].iloc[0] if len(tables[0][1]) else float("nan")
        a.set_title(f"Galaxy cluster at $z = 0$, standard resolution, "
                    f"$M_{{200}} = {sci(float(m200))}\\,$M$_\\odot$", fontsize=10)
    save(fig, out)
    plt.close(fig)
    return fig
