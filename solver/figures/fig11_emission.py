"""Fig. 11: synthetic X-ray intensity log10 I_X (erg/s/cm^2) of the high-resolution Cleaned
cluster at z = 0 in the xy, xz and yz planes with the 1.4 GHz radio intensity I_R as contours
at 1e4, 1e5 and 1e6 Jy (left; the levels inside the map's range of I_R, each panel's title
saying which, or that none is), and the point-by-point log I_R - log I_X of the pixels with the
least-squares fits of eq. 17 over all pixels (blue) and over I_X <= 1e-4 erg/s/cm^2 (red)
(right), their slopes in the legend.

Colour scale: the paper's maps reach I_X ~ 1e-3; the scale runs over four decades below the
brightest pixel of the three projections (fixed, so the panels compare)."""
import json

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..analysis.mhd_tests import read_maps
from . import save
from .cluster_maps import sci

PLANES = ("xy", "xz", "yz")
CONTOURS_JY = (1e4, 1e5, 1e6)
DECADES = 4.0
FIT_STYLE = {"all": ("tab:blue", "all pixels"), "faint": ("tab:red", r"$I_X \leq 10^{-4}$")}


def decades(values):
    """Mathtext 10^{a,b,...} of decades (e.g. 1e4, 1e5 -> 10^{4,5})."""
    return "$10^{" + ",".join(f"{np.log10(v):.0f}" for v in values) + "}$"


def contour_note(levels, lo, hi):
    """What the contours of a map with finite I_R in [lo, hi] Jy show: the levels drawn, or
    that no level of CONTOURS_JY is in the range (then there are no contours)."""
    if levels:
        return f"$I_R$ contours at {decades(levels)} Jy"
    return (f"no $I_R$ contour level ({decades(CONTOURS_JY)} Jy) within the map's range,\n"
            f"$I_R$ = ${sci(lo, 2)}$ to ${sci(hi, 2)}$ Jy")


def plot(maps, fits, out):
    """maps: [emission.h5] of the run; fits: [emission_fit.csv] of the same run. Returns the
    (closed) figure."""
    if not maps:
        raise ValueError("fig11_emission needs the emission maps of one run")
    arrays, attrs = read_maps(maps[0])
    table = pd.read_csv(fits[0])
    extents = json.loads(attrs["extent_kpc"])
    centre = np.asarray(attrs["centre_kpc"], float)
    jy = float(attrs["jansky_per_I_R"])
    with np.errstate(divide="ignore"):
        logx = {p: np.log10(arrays[f"I_X_{p}"]) for p in PLANES}
    top = max(np.nanmax(np.where(np.isfinite(v), v, np.nan)) for v in logx.values())
    fig, axes = plt.subplots(3, 2, figsize=(9.5, 12), layout="constrained")
    fig.get_layout_engine().set(wspace=0.1)  # the colour bars' labels clear of the scatter's
    for row, plane in enumerate(PLANES):
        ax = axes[row, 0]
        ext = np.asarray(extents[plane], float)
        i, j = "xyz".index(plane[0]), "xyz".index(plane[1])
        ext = (ext - np.repeat(centre[[i, j]], 2)) / 1000.0  # Mpc from the centre
        im = ax.imshow(logx[plane], origin="lower", extent=tuple(ext), cmap="inferno",
                       vmin=top - DECADES, vmax=top, interpolation="nearest")
        radio = arrays[f"I_R_{plane}"] * jy
        finite = radio[np.isfinite(radio)]
        lo, hi = (finite.min(), finite.max()) if finite.size else (np.nan, np.nan)
        levels = [c for c in CONTOURS_JY if lo < c < hi]  # those contour() can draw
        if levels:
            ax.contour(radio, levels=levels, origin="lower", extent=tuple(ext),
                       colors="white", linewidths=0.8)  # extent as imshow's: pixel edges
        ax.set_xlabel(f"${plane[0]}$ [Mpc]")
        ax.set_ylabel(f"${plane[1]}$ [Mpc]")
        ax.set_title(f"{plane.upper()}: " + r"$\log_{10} I_X$" + "\n"
                     + contour_note(levels, lo, hi), fontsize=9)
        fig.colorbar(im, ax=ax, label=r"$\log_{10} I_X$ [erg s$^{-1}$ cm$^{-2}$]", shrink=0.85)
        ax = axes[row, 1]
        ix, ir = arrays[f"I_X_{plane}"].ravel(), arrays[f"I_R_{plane}"].ravel() * jy
        ok = (ix > 0) & (ir > 0)
        ax.plot(np.log10(ix[ok]), np.log10(ir[ok]), ",", color="0.4", alpha=0.5)
        xs = np.linspace(np.log10(ix[ok]).min(), np.log10(ix[ok]).max(), 2) if ok.any() else []
        for subset, (colour, label) in FIT_STYLE.items():
            fit = table[(table["projection"] == plane) & (table["subset"] == subset)]
            if fit.empty or not np.isfinite(fit["slope"].iloc[0]):
                continue
            b, a = float(fit["slope"].iloc[0]), float(fit["intercept"].iloc[0])
            ax.plot(xs, a + b * np.asarray(xs) + np.log10(jy), color=colour,
                    label=f"{label}: slope {b:.2f}")
        ax.set_xlabel(r"$\log_{10} I_X$ [erg s$^{-1}$ cm$^{-2}$]")
        ax.set_ylabel(r"$\log_{10} I_R$ [Jy]")
        ax.legend(fontsize=8, loc="upper left")
    fig.suptitle(f"{attrs['label']} (high resolution), z = {float(attrs['redshift']):.2f}, "
                 f"$L_{{X,500}}$ = {float(attrs['L_X500_erg_s']):.3g} erg/s", fontsize=11)
    save(fig, out)
    plt.close(fig)
    return fig
