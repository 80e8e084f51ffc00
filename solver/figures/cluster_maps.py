"""Shared drawing of the cluster figures (the paper's sec. 4, Figs 5-10): the slice grids of
Figs 5, 6 and 9, and the scheme styles and table reading of the line plots of Figs 7, 8 and 10.

Slice grids. One panel per scheme and quantity, a colour bar per quantity shared by its panels:
density log10(rho / Msun kpc^-3), field amplitude log10(|B| / G) and the divergence error
eps_B = log10(h_G |div B| / |B|) (eq. 8 in the paper's convention, h_G = 2h: the slices' value
+ log10 2, solver.analysis.divb_error_paper; already a logarithm, so on a linear scale). Axes
are x and y in Mpc relative to the halo centre, with a dashed circle of r200. Figs 5 and 6 have
one column per scheme and the quantities in rows; Fig. 9 the transpose (the paper's layouts).

Colour limits. The paper's text gives none, and its Figs 6 and 9 are "the same as Fig. 5", so
every slice figure uses one fixed scale per quantity (panels of different figures compare):
* density 10^0 to 10^6 Msun/kpc^3: from ~0.15 times the mean baryon density at z = 0
  (Omega_b rho_crit = 6.3 Msun/kpc^3 for WMAP5) in the voids at the slice's corners to the
  cluster core (~10^-25 g/cm^3 = 1.5e6 Msun/kpc^3);
* |B| 10^-12 to 10^-5 G: below the 1e-11 G seed (expanded regions) up to the few-uG cores the
  paper reports (1e-6 G in Control and Constant, 1.5-2.5 uG in the high-resolution Cleaned
  cluster), so the 1e-10 G of TP13 cleaned is on the same scale;
* eps_B from -3 to +1, i.e. |h div B| from 0.1 per cent to ten times |B|: sec. 4 has the
  cleaned runs at a few per cent (eps_B ~ -1.5, mid-scale) and Control's divergence ~10 times
  the field (eps_B ~ +1, the top of the scale; beyond saturates); the idealised Figs 2 and 4 use -4..0, shifted
  up here by one decade because the uncleaned cluster runs exceed |B|.
Values outside a range take the end colours (the colour bars are extended); pixels with no gas
(density 0, |B| or eps_B NaN) are light grey; eps_B = -inf (div B = 0 exactly) is the lowest
colour.

Line styles. One colour per scheme (SCHEME_STYLE), the same in Figs 7, 8 and 10; schemes
without hyperbolic cleaning solid, cleaned ones dashed."""
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.patches import Circle

from ..analysis import divb_error_paper
from ..analysis.mhd_tests import read_maps
from ..schemes import SCHEMES
from . import EPS_B_PAPER, log_ticks

# map name in slices.h5: (colour-bar label, colour map, (vmin, vmax), take log10)
SLICE_QUANTITY = {
    "rho_msun_kpc3": (r"$\log_{10}\,\rho$ [M$_\odot$ kpc$^{-3}$]", "viridis", (0.0, 6.0), True),
    "B_gauss": (r"$\log_{10}\,|B|$ [G]", "inferno", (-12.0, -5.0), True),
    "divb_error": (EPS_B_PAPER, "magma", (-3.0, 1.0), False),
}
SLICE_ROWS = list(SLICE_QUANTITY)  # density, field amplitude, divergence error
NO_GAS = "0.85"  # colour of pixels without gas

SCHEME_STYLE = {  # the paper's Table 1 schemes; the same colour in every cluster line plot
    "control": dict(color="k", ls="-"),
    "constant": dict(color="tab:orange", ls="-"),
    "standard": dict(color="tab:blue", ls="-"),
    "cleaned": dict(color="tab:green", ls="--"),
    "pm05_cleaned": dict(color="tab:purple", ls="--"),
    "tp13_cleaned": dict(color="tab:red", ls="--"),
}
SCHEME_ORDER = list(SCHEME_STYLE)
EXTRA_COLOURS = ["tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]


def scheme_label(key):
    """The paper's name of a scheme key (the key itself if it is not in Table 1)."""
    return SCHEMES[key].label if key in SCHEMES else str(key)


def scheme_style(key):
    """Line colour and style of a scheme (unknown keys get a fixed colour from their name)."""
    if key in SCHEME_STYLE:
        return dict(SCHEME_STYLE[key])
    return dict(color=EXTRA_COLOURS[sum(map(ord, str(key))) % len(EXTRA_COLOURS)], ls=":")


def read_table(path):
    """(scheme key, DataFrame) of a profiles.csv or history.csv; the key from the ``scheme``
    column, else the run folder's name (results/.../{scheme}/table.csv)."""
    df = pd.read_csv(path)
    keys = df["scheme"].dropna() if "scheme" in df else pd.Series(dtype=object)
    key = str(keys.iloc[0]) if len(keys) else Path(path).parent.name
    return key, df


def as_paths(paths):
    """A list of paths (a single path, e.g. a one-file Snakemake input, becomes [path])."""
    if isinstance(paths, (str, os.PathLike)):
        return [paths]
    return list(paths)


def read_tables(paths):
    """[(key, DataFrame)] of the paths, in Table 1 order (unknown schemes last, as given)."""
    tables = [read_table(p) for p in as_paths(paths)]
    rank = {k: i for i, k in enumerate(SCHEME_ORDER)}
    return sorted(tables, key=lambda t: rank.get(t[0], len(rank)))


def positive(x, y):
    """The (x, y) points with finite x and finite, positive y (for a log axis)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y) & (y > 0)
    return x[ok], y[ok]


def finite(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    return x[ok], y[ok]


def sci(x, digits=3):
    """x as mathtext a x 10^b (``nan`` if not finite)."""
    if not np.isfinite(x):
        return r"\mathrm{nan}"
    if x == 0:
        return "0"
    e = int(np.floor(np.log10(abs(x))))
    m = x / 10.0 ** e
    return rf"{m:.{digits}g}\times10^{{{e}}}"


def sci_range(lo, hi, decimals=2):
    """lo to hi as mathtext on the exponent of hi, "8.32 to 8.42 x 10^12" (a hyphen between
    two numbers reads as a minus sign)."""
    e = int(np.floor(np.log10(abs(hi))))
    a, b = lo / 10.0 ** e, hi / 10.0 ** e
    return rf"{a:.{decimals}f}\;\mathrm{{to}}\;{b:.{decimals}f}\times10^{{{e}}}"


def slice_image(arrays, name):
    """The image drawn for one slice quantity (see the module docstring for its NaN/inf)."""
    vmin = SLICE_QUANTITY[name][2][0]
    a = np.asarray(arrays[name], float)
    if name == "divb_error":
        a = divb_error_paper(a)
    if SLICE_QUANTITY[name][3]:
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.log10(np.where(a > 0, a, np.nan))
    return np.where(np.isneginf(a), vmin, a)


def _cmap(name):
    return plt.get_cmap(SLICE_QUANTITY[name][1]).with_extremes(bad=NO_GAS)


def slice_grid(slices, schemes_in="columns", panel=2.7, title=None):
    """A figure of the slices.h5 files ``slices`` (in order) x the three quantities; schemes in
    columns (Figs 5, 6) or rows (Fig. 9). Raises ValueError for an empty list."""
    slices = as_paths(slices)
    if not slices:
        raise ValueError("no slices.h5 given: a cluster slice figure needs at least one scheme")
    if schemes_in not in ("columns", "rows"):
        raise ValueError(f"schemes_in must be 'columns' or 'rows', not {schemes_in!r}")
    tables = [read_maps(p) for p in slices]
    n, q = len(tables), len(SLICE_ROWS)
    by_col = schemes_in == "columns"
    nrow, ncol = (q, n) if by_col else (n, q)
    width = max(panel * ncol + (1.4 if by_col else 0.6), 5.0)  # room for the 2-line title
    fig, axes = plt.subplots(nrow, ncol, figsize=(width, panel * nrow + (0.8 if by_col else 1.5)),
                             squeeze=False, sharex=True, sharey=True, constrained_layout=True)
    for j, name in enumerate(SLICE_ROWS):
        label, _, (vmin, vmax), _ = SLICE_QUANTITY[name]
        line = axes[j, :] if by_col else axes[:, j]
        im = None
        for i, (arrays, attrs) in enumerate(tables):
            ax = line[i]
            ext = np.asarray(attrs["extent"], float) / 1e3  # kpc -> Mpc
            im = ax.imshow(slice_image(arrays, name), origin="lower", extent=tuple(ext),
                           cmap=_cmap(name), vmin=vmin, vmax=vmax, interpolation="nearest")
            r200 = float(attrs.get("r200_kpc", np.nan))
            if np.isfinite(r200) and r200 > 0:
                ax.add_patch(Circle((0.0, 0.0), r200 / 1e3, fill=False, ec="w", lw=0.8,
                                    ls="--", alpha=0.8))
            ax.set_xlim(ext[0], ext[1])
            ax.set_ylim(ext[2], ext[3])
            ax.set_aspect("equal")
        fig.colorbar(im, ax=line.tolist(), label=label, shrink=0.9, pad=0.01, extend="both",
                     location="right" if by_col else "bottom")
    for i, (_, attrs) in enumerate(tables):
        name = attrs.get("label") or scheme_label(attrs.get("scheme", "?"))
        if by_col:
            axes[0, i].set_title(name, fontsize=10)
        else:
            axes[i, 0].set_ylabel(f"{name}\n$y$ [Mpc]")
    if not by_col:
        for j, name in enumerate(["density", "magnetic field amplitude", "divergence error"]):
            axes[0, j].set_title(name, fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel(r"$x$ [Mpc]")
    if by_col:
        for ax in axes[:, 0]:
            ax.set_ylabel(r"$y$ [Mpc]")
    attrs = tables[0][1]
    z = float(attrs.get("redshift", np.nan))
    m200 = [float(a.get("m200_msun", np.nan)) for _, a in tables]
    m200 = [m for m in m200 if np.isfinite(m)]
    if not m200:
        mass = r"$M_{200}$ not found"
    elif np.isclose(min(m200), max(m200), rtol=5e-3):
        mass = f"$M_{{200}} = {sci(m200[0])}\\,$M$_\\odot$"
    else:
        mass = f"$M_{{200}} = {sci_range(min(m200), max(m200))}\\,$M$_\\odot$"
    head = f"{title}, " if title else ""
    fig.suptitle(f"{head}$z = {abs(z):.2g}$, {mass}\n"
                 r"xy slices through the centre, dashed circle: $r_{200}$", fontsize=9.5)
    return fig


def mark_r200(axes, tables, label=True):
    """A dotted vertical line at the median r200 (kpc) of the profile tables on each axis,
    labelled by a tick above the first axis (outside the panel, so no legend or curve hides
    it)."""
    r200 = np.array([df["r200_kpc"].iloc[0] for _, df in tables
                     if "r200_kpc" in df and len(df)], float)
    r200 = r200[np.isfinite(r200) & (r200 > 0)]
    if not r200.size:
        return None
    r = float(np.median(r200))
    for ax in axes:
        ax.axvline(r, color="0.5", lw=0.8, ls=":", zorder=0)
    if label:
        top = axes[0].secondary_xaxis("top")
        top.set_xticks([r], labels=[r"$r_{200}$"], fontsize=8, color="0.4")
        top.set_xticks([], minor=True)
    return r


def log_y(ax):
    """A log y axis, if anything positive is drawn on it (an empty log axis cannot be drawn)."""
    if any((np.asarray(line.get_ydata(), float) > 0).any() for line in ax.get_lines()):
        ax.set_yscale("log")


def plot_eta(ax, tables, suffix="", **extra):
    """The applied-resistivity profiles (eta > 0) on a log axis, labelled with the scheme's
    name + suffix, styled as SCHEME_STYLE updated by ``extra``; returns the schemes left out,
    {key: "zero"} for those applying no resistivity (eta = 0 wherever there is gas) and
    {key: "no data"} for those with no finite eta at all."""
    omitted = {}
    for key, df in tables:
        r, eta = positive(df["r_kpc"], df["eta_cm2_s"])
        if not eta.size:
            any_finite = np.isfinite(df["eta_cm2_s"].to_numpy(float)).any()
            omitted[key] = "zero" if any_finite else "no data"
            continue
        style = {"marker": "o", "ms": 2.5, **scheme_style(key), **extra}
        ax.plot(r, eta, label=scheme_label(key) + suffix, **style)
    log_y(ax)
    return omitted


def omitted_note(omitted):
    """One line naming the schemes plot_eta left out, or '' if none."""
    zero = sorted({scheme_label(k) for k, why in omitted.items() if why == "zero"})
    empty = sorted({scheme_label(k) for k, why in omitted.items() if why != "zero"})
    parts = ([f"{', '.join(zero)} (no resistivity, $\\eta = 0$)"] if zero else []) + \
        ([f"{', '.join(empty)} (no gas in any bin)"] if empty else [])
    return "not drawn: " + "; ".join(parts) if parts else ""


def radius_axis(ax, tables):
    """Log radius axis in kpc over the profiles' shells, labelled 10, 100, 1000."""
    lo = [df["r_lo_kpc"].min() for _, df in tables if "r_lo_kpc" in df]
    hi = [df["r_hi_kpc"].max() for _, df in tables if "r_hi_kpc" in df]
    ax.set_xscale("log")
    lo, hi = np.nanmin(lo, initial=np.inf), np.nanmax(hi, initial=-np.inf)
    if np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi:
        ax.set_xlim(lo, hi)
    log_ticks(ax.xaxis, subs=(1.0,))
    ax.set_xlabel(r"$r$ [kpc]")
