"""Shared drawing of the 2D MHD map figures (Figs 1-4): a grid of panels, one column per scheme
(and the Athena++ reference), one row per quantity, a colour bar per row shared by its panels.

Colour limits. The paper's text gives no colour-bar limits, so each row has one fixed scale:
for quantities the reference has (density, magnetic pressure) its minimum and maximum at that
time, so that every panel of the row is on the grid code's scale; alpha_B on [0, 1] (the switch's
range, alpha_B_max = 1); the divergence error eps_B = log10(h_G |div B|/|B|), already a logarithm,
on a linear scale over [-4, 0] (from 1e-4 to 100 per cent of |B|), in the paper's convention
(h_G = 2h, solver.analysis.divb_error_paper), as the paper's Figs 2 and 4 are compared with."""
import matplotlib.pyplot as plt
import numpy as np

from ..analysis import divb_error_paper
from ..analysis.mhd_tests import read_maps, read_reference
from . import EPS_B_PAPER

REFERENCE_LABEL = "Athena++"
QUANTITY = {  # map name: (colour-bar label, colour map, reference dataset or None)
    "rho": (r"$\rho$", "viridis", "rho"),
    "pmag": (r"$B^2/2$", "inferno", "Pmag"),
    "alpha_B": (r"$\alpha_B$", "cividis", None),
    "divb_error": (EPS_B_PAPER, "magma", None),
}
SHOWN = {"divb_error": divb_error_paper}  # the map's values -> the values drawn
FIXED_LIMITS = {"alpha_B": (0.0, 1.0), "divb_error": (-4.0, 0.0)}


def limits(name, reference=None):
    """(vmin, vmax) of a row: FIXED_LIMITS, else the reference's range."""
    if name in FIXED_LIMITS:
        return FIXED_LIMITS[name]
    return float(np.nanmin(reference)), float(np.nanmax(reference))


def map_grid(maps, quantities, reference=None, panel=2.6, suptitle=None):
    """A figure of ``len(quantities)`` rows and one column per maps file (+ the reference if
    given). maps: paths of mhd_tests.maps_table files, in column order; reference: path of the
    Athena++ file at the same time (its columns show the quantities it has)."""
    tables = [read_maps(p) for p in maps]
    ref = read_reference(reference) if reference is not None else None
    ncol = len(tables) + (ref is not None)
    fig, axes = plt.subplots(len(quantities), ncol, figsize=(panel * ncol + 1.2,
                                                              panel * len(quantities) + 0.5),
                             squeeze=False, sharex=True, sharey=True, constrained_layout=True)
    for row, name in enumerate(quantities):
        label, cmap, ref_key = QUANTITY[name]
        ref_img = ref[0][ref_key] if ref is not None and ref_key is not None else None
        vmin, vmax = limits(name, ref_img)
        im = None
        for col, (arr, attrs) in enumerate(tables):
            ax = axes[row, col]
            im = ax.imshow(SHOWN.get(name, np.asarray)(arr[name]), origin="lower",
                           extent=tuple(attrs["extent"]), cmap=cmap,
                           vmin=vmin, vmax=vmax, interpolation="nearest")
            if row == 0:
                ax.set_title(attrs["label"], fontsize=10)
        if ref is not None:
            ax = axes[row, -1]
            if ref_img is not None:
                xf, yf = ref[0]["x_faces"], ref[0]["y_faces"]
                im = ax.imshow(ref_img, origin="lower", extent=(xf[0], xf[-1], yf[0], yf[-1]),
                               cmap=cmap, vmin=vmin, vmax=vmax, interpolation="nearest")
            else:
                ax.axis("off")
            if row == 0:
                ax.set_title(REFERENCE_LABEL, fontsize=10)
        fig.colorbar(im, ax=axes[row, :].tolist(), label=label, shrink=0.9, pad=0.01)
        for ax in axes[row]:
            ax.set_aspect("equal")
        axes[row, 0].set_ylabel(r"$y$")
    for ax in axes[-1]:
        ax.set_xlabel(r"$x$")
    if suptitle:
        t = tables[0][1]["time"] if tables else float(ref[1]["time"])
        res = f", {tables[0][1]['resolution']} particles per row" if tables else ""
        fig.suptitle(f"{suptitle}, $t = {t:g}${res}", fontsize=11)
    return fig
