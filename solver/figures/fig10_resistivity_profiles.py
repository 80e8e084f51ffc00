"""Fig. 10: radial profiles of the applied resistivity eta (cm^2/s, log; for the switches the eta
their artificial term applies, analysis.cluster.artificial_eta) of the cluster at z = 0
in the standard-resolution runs (thin lines, the colours of Fig. 7) and in the higher-resolution
PM05 cleaned run (thick line, squares), against radius (kpc, log). Schemes not drawn (no
resistivity, eta = 0, or no gas in any bin) are named in the title. When both resolutions of a
scheme are given, the title has the median ratio of the high- to the standard-resolution eta
over the radii they share (log-log interpolation; the paper reports a factor of ~10 for PM05
cleaned)."""
import matplotlib.pyplot as plt
import numpy as np

from . import save
from .cluster_maps import (mark_r200, omitted_note, plot_eta, positive, radius_axis, read_tables,
                           scheme_label)

HIGH_STYLE = dict(lw=2.6, marker="s", ms=4, ls="-")


def median_ratio(high, standard):
    """Median of eta_high / eta_standard at the high run's radii inside the standard run's
    radial range (eta interpolated in log r, log eta); NaN without common radii."""
    rh, eh = positive(high["r_kpc"], high["eta_cm2_s"])
    rs, es = positive(standard["r_kpc"], standard["eta_cm2_s"])
    if rh.size == 0 or rs.size < 2:
        return float("nan")
    inside = (rh >= rs.min()) & (rh <= rs.max())
    if not inside.any():
        return float("nan")
    order = np.argsort(rs)
    std = 10.0 ** np.interp(np.log10(rh[inside]), np.log10(rs[order]), np.log10(es[order]))
    return float(np.median(eh[inside] / std))


def plot(standard, high, out):
    """standard: cosmo/standard/{scheme}/profiles.csv per scheme; high: cosmo/high/{scheme}/
    profiles.csv (the paper: PM05 cleaned only). Returns the (closed) figure."""
    std, hi = read_tables(standard), read_tables(high)
    fig, ax = plt.subplots(figsize=(6.5, 4.8), constrained_layout=True)
    omitted = plot_eta(ax, std)
    omitted_high = plot_eta(ax, hi, suffix=", high resolution", **HIGH_STYLE)
    notes = [n for n in (omitted_note(omitted), omitted_note(omitted_high).replace(
        "not drawn:", "not drawn, high resolution:")) if n]
    std_by_key = dict(std)
    for key, df in hi:
        if key in std_by_key:
            ratio = median_ratio(df, std_by_key[key])
            if np.isfinite(ratio):
                notes.append(f"{scheme_label(key)}: median $\\eta_{{\\rm high}}/"
                             f"\\eta_{{\\rm standard}} = {ratio:.3g}$")
    ax.set_ylabel(r"$\eta$ [cm$^2$ s$^{-1}$]")
    radius_axis(ax, std + hi)
    mark_r200([ax], std + hi)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8, loc="best", title="standard resolution unless noted",
                  title_fontsize=8)
    title = "Applied resistivity of the cluster at $z = 0$"
    ax.set_title("\n".join([title, *notes]), fontsize=9)
    save(fig, out)
    plt.close(fig)
    return fig
