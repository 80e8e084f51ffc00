"""The cluster figures (Figs 5-10) re-plot from small synthetic tables with the columns that
solver/analysis/cluster.py writes, including all-NaN bins, rows and pixels."""
import json

import numpy as np
import pandas as pd
import pytest
from matplotlib.contour import ContourSet

from solver.analysis.mhd_tests import write_maps
from solver.figures import (fig05_cluster_maps, fig06_cluster_maps_cleaned,
                            fig07_cluster_profiles, fig08_cluster_history,
                            fig09_cluster_maps_high, fig10_resistivity_profiles, fig11_emission)
from solver.figures.cluster_maps import SCHEME_STYLE, scheme_label, slice_image
from solver.schemes import SCHEMES
from tests.test_figures import cut_off, overlapping

ALL = ["standard", "control", "constant", "cleaned", "pm05_cleaned", "tp13_cleaned"]
R200 = 780.0


def slices(path, scheme, n=24, width=3000.0, empty=False, m200=1.5e14):
    """A slices.h5 as cluster.slices_table writes it (empty: no gas at all)."""
    x = (np.arange(n) + 0.5) / n * width - width / 2
    xx, yy = np.meshgrid(x, x)
    r = np.hypot(xx, yy) + 10.0
    rho = 1e5 / (1 + (r / 200.0) ** 2)
    B = 1e-7 * (rho / rho.max()) ** 0.7
    divb = np.log10(0.03 + 0 * r)
    rho[0, :3] = 0.0          # no gas
    B[0, :3] = np.nan
    divb[0, :3] = np.nan
    divb[1, :3] = -np.inf     # div B = 0 exactly
    if empty:
        rho[:] = 0.0
        B[:] = np.nan
        divb[:] = np.nan
    write_maps(path, {
        "arrays": {"rho_msun_kpc3": rho, "B_gauss": B, "divb_error": divb, "x_kpc": x,
                   "y_kpc": x},
        "attrs": {"extent": np.array([-width / 2, width / 2, -width / 2, width / 2]),
                  "redshift": 0.0, "scheme": scheme, "label": SCHEMES[scheme].label,
                  "centre_kpc": np.array([1e4, 1e4, 1e4]), "r200_kpc": R200,
                  "m200_msun": m200, "n_gas": n * n}})
    return path


def profiles(path, scheme, nan_all=False, scale=1.0):
    """A profiles.csv: 24 log shells in 0.02..3 r200, the innermost empty."""
    edges = np.geomspace(0.02, 3.0, 25) * R200
    r = np.sqrt(edges[1:] * edges[:-1])
    n_gas = np.where(np.arange(24) < 3, 0, 50)
    has = (n_gas > 0) & (not nan_all)
    resistive = SCHEMES[scheme].resistivity != "none"
    df = pd.DataFrame({
        "r_kpc": r, "r_lo_kpc": edges[:-1], "r_hi_kpc": edges[1:], "r_over_r200": r / R200,
        "n_gas": np.where(nan_all, 0, n_gas),
        "B_gauss": np.where(has, 1e-7 * (1 + r / 100.0) ** -1.5, np.nan),
        "alpha_B": np.where(has, 0.1 if resistive else 0.0, np.nan),
        "eta_cm2_s": np.where(has, scale * 6.4e27 * (r / R200) ** 0.3 if resistive else 0.0,
                              np.nan),
        "mean_log_divb_error": np.where(has, -1.5 + 0.2 * np.log10(r / R200), np.nan),
        "scheme": scheme, "r200_kpc": R200, "m200_msun": 1.5e14})
    df.to_csv(path, index=False)
    return path


def history(path, scheme, nan_all=False):
    """A history.csv from z = 3 to 0, no progenitor found at the first outputs."""
    z = np.linspace(3.0, 0.0, 20)
    found = (z < 2.5) & (not nan_all)
    m = np.where(found, 1.5e14 * np.exp(-0.8 * z), np.nan)
    df = pd.DataFrame({
        "redshift": z, "log1pz": np.log10(1 + z), "scheme": scheme, "m200_msun": m,
        "r200_kpc": np.where(found, R200 / (1 + z), np.nan),
        "emag_erg_cm3": np.where(found, 1e-14 * np.exp(-2 * z), np.nan),
        "mean_log_divb_error": np.where(found, -1.0 - 0.1 * z, np.nan),
        "n_gas_r200": np.where(found, 1000, np.nan),
        **{f"centre_{c}_kpc": np.where(found, 1e4, np.nan) for c in "xyz"}})
    df.to_csv(path, index=False)
    return path


def written(out):
    return out.stat().st_size > 1000 and out.with_suffix(".png").stat().st_size > 1000


def texts(fig):
    """Every text of a figure: titles, labels, legend entries, annotations."""
    out = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text"))]
    return " | ".join(out)


@pytest.mark.parametrize("module, schemes", [
    (fig05_cluster_maps, ["control", "constant", "standard"]),
    (fig06_cluster_maps_cleaned, ["cleaned", "pm05_cleaned", "tp13_cleaned"]),
    (fig09_cluster_maps_high, ["pm05_cleaned", "cleaned"]),
])
def test_slice_figures(tmp_path, module, schemes):
    paths = [slices(tmp_path / f"{s}.h5", s, empty=(i == 1)) for i, s in enumerate(schemes)]
    out = tmp_path / "fig" / f"{module.__name__.split('.')[-1]}.pdf"
    fig = module.plot(slices=paths, out=out)
    assert written(out)
    txt = texts(fig)
    assert all(SCHEMES[s].label in txt for s in schemes)
    assert len(fig.axes) == 3 * len(schemes) + 3  # panels + a colour bar per quantity


def test_slice_figure_mass_range(tmp_path):
    """Masses that differ: the title's range reads "1.50 to 1.62 x 10^14", not
    "1.5e14-1.62e14" (a minus sign)."""
    paths = [slices(tmp_path / f"{s}.h5", s, m200=m) for s, m in
             [("control", 1.5e14), ("constant", 1.62e14), ("standard", 1.55e14)]]
    fig = fig05_cluster_maps.plot(paths, tmp_path / "fig05.pdf")
    title = fig.get_suptitle()
    assert r"$M_{200} = 1.50\;\mathrm{to}\;1.62\times10^{14}\,$M$_\odot$" in title
    assert "$-$" not in title


def test_slice_figure_fewer_schemes_and_empty(tmp_path):
    out = tmp_path / "one.pdf"
    fig05_cluster_maps.plot(str(slices(tmp_path / "a.h5", "standard")), out)  # a bare path
    assert written(out)
    with pytest.raises(ValueError, match="at least one scheme"):
        fig06_cluster_maps_cleaned.plot([], tmp_path / "none.pdf")


def test_slice_image_masks():
    """No gas is NaN, div B = 0 (eps_B = -inf) the lowest colour, and eps_B is drawn in the
    paper's convention: the slices' (ours, support 2h) + log10 2."""
    arrays = {"rho_msun_kpc3": np.array([0.0, 10.0]),
              "divb_error": np.array([-np.inf, np.nan, -1.5])}
    rho = slice_image(arrays, "rho_msun_kpc3")
    assert np.isnan(rho[0]) and rho[1] == pytest.approx(1.0)
    divb = slice_image(arrays, "divb_error")
    assert divb[0] == -3.0 and np.isnan(divb[1]) and divb[2] == pytest.approx(-1.5 + 0.30103)


def test_fig07_profiles(tmp_path):
    paths = [profiles(tmp_path / f"{s}.csv", s, nan_all=(s == "tp13_cleaned")) for s in ALL]
    out = tmp_path / "fig07.pdf"
    fig = fig07_cluster_profiles.plot(profiles=paths, out=out)
    assert written(out)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend == [SCHEMES[s].label for s in SCHEME_STYLE]  # Table 1 order, all six
    eta_lines = [ln.get_label() for ln in fig.axes[1].get_lines() if len(ln.get_xdata())]
    assert "Control" not in eta_lines and "Cleaned" not in eta_lines and "Standard" in eta_lines
    assert "Control" in fig.axes[1].get_title(loc="left")
    drawn = fig.axes[2].get_lines()[0]  # Control's divergence error, the paper's convention
    table = pd.read_csv(paths[ALL.index("control")]).dropna(subset=["mean_log_divb_error"])
    assert np.allclose(drawn.get_ydata(), table["mean_log_divb_error"] + np.log10(2.0))
    assert "h_{\\rm G}" in fig.axes[2].get_ylabel()
    # the r200 line's label: drawn above the top panel (outside it, so the legend, wherever
    # "best" puts it, cannot hide it), touching no other text
    label = [t for t in fig.findobj(lambda a: hasattr(a, "get_text"))
             if t.get_text() == "$r_{200}$" and t.get_visible()]
    assert len(label) == 1
    assert overlapping(fig, label + [fig.axes[0].get_legend()]) == []
    assert label[0].get_window_extent().y0 >= fig.axes[0].get_window_extent().y1
    assert overlapping(fig) == []


def test_fig07_all_nan(tmp_path):
    out = tmp_path / "fig07_nan.pdf"
    fig07_cluster_profiles.plot([profiles(tmp_path / "c.csv", "control", nan_all=True)], out)
    assert written(out)


def test_fig08_history(tmp_path):
    paths = [history(tmp_path / f"{s}.csv", s, nan_all=(s == "control")) for s in ALL]
    out = tmp_path / "fig08.pdf"
    fig = fig08_cluster_history.plot(histories=paths, out=out)
    assert written(out)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert sorted(legend) == sorted(scheme_label(s) for s in ALL)
    lo, hi = fig.axes[2].get_xlim()
    assert lo == pytest.approx(np.log10(4.0)) and hi == 0.0  # z = 3 on the left


def test_fig10_resistivity(tmp_path):
    std = [profiles(tmp_path / f"{s}.csv", s) for s in
           ["standard", "constant", "pm05_cleaned", "tp13_cleaned", "cleaned"]]
    high = [profiles(tmp_path / "high.csv", "pm05_cleaned", scale=10.0)]
    out = tmp_path / "fig10.pdf"
    fig = fig10_resistivity_profiles.plot(standard=std, high=high, out=out)
    assert written(out)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "PM05 cleaned, high resolution" in legend and "Standard" in legend
    title = fig.axes[0].get_title()
    assert "Cleaned" in title and "= 10$" in title  # omitted scheme and the ratio


def test_fig10_all_nan_and_empty(tmp_path):
    out = tmp_path / "fig10_nan.pdf"
    fig10_resistivity_profiles.plot([profiles(tmp_path / "s.csv", "standard", nan_all=True)],
                                    [], out)
    assert written(out)


def emission(path, fits_path, radio_jy, n=32):
    """An emission.h5 and emission_fit.csv as cluster.emission_table writes them, with the
    radio maps ``radio_jy`` {plane: I_R in Jy} (I_X a centred power law)."""
    x = (np.arange(n) + 0.5) / n * 2900.0 - 1450.0
    r = np.hypot(*np.meshgrid(x, x)) + 30.0
    arrays = {}
    for plane in fig11_emission.PLANES:
        arrays[f"I_X_{plane}"] = 1e-3 * (r / 30.0) ** -2
        arrays[f"I_R_{plane}"] = radio_jy[plane](r) / 1e23
    centre = [1e4, 1e4, 1e4]
    extent = {p: [c - 1450.0, c + 1450.0, c - 1450.0, c + 1450.0] for p, c in
              zip(fig11_emission.PLANES, centre)}
    write_maps(path, {"arrays": arrays, "attrs": {
        "extent_kpc": json.dumps(extent), "centre_kpc": centre, "jansky_per_I_R": 1e23,
        "redshift": 0.0, "L_X500_erg_s": 1e43, "scheme": "cleaned", "label": "Cleaned"}})
    pd.DataFrame([{"projection": p, "subset": s, "slope": 1.0, "intercept": -19.0}
                  for p in fig11_emission.PLANES for s in ("all", "faint")]).to_csv(
        fits_path, index=False)
    return path, fits_path


def test_fig11_emission(tmp_path):
    """A contour level is drawn only where it is inside the map's I_R range, and the title
    says which, or that none is; no text overlaps or crowds another."""
    maps, fits = emission(tmp_path / "emission.h5", tmp_path / "emission_fit.csv", {
        "xy": lambda r: 1e5 * (r / 30.0) ** -1,   # 1e5 down to ~1e3 Jy: 1e4 only inside
        "xz": lambda r: 300.0 * r.min() / r,       # below every level, at most 300 Jy
        "yz": lambda r: 0.0 * r})                  # no radio emission
    fig = fig11_emission.plot([maps], [fits], tmp_path / "fig11.pdf")
    assert written(tmp_path / "fig11.pdf")
    maps_axes = [ax for ax in fig.axes if ax.get_title().startswith(("XY", "XZ", "YZ"))]
    titles = [ax.get_title() for ax in maps_axes]
    contours = [[c for c in ax.collections if isinstance(c, ContourSet)] for ax in maps_axes]
    assert "$I_R$ contours at $10^{4}$ Jy" in titles[0]
    assert [list(c.levels) for c in contours[0]] == [[1e4]]
    for title, drawn in zip(titles[1:], contours[1:]):
        assert "no $I_R$ contour level ($10^{4,5,6}$ Jy) within the map's range" in title
        assert "contours at" not in title and drawn == []
    assert r"3\times10^{2}$ Jy" in titles[1] and "$0$ to $0$ Jy" in titles[2]
    assert overlapping(fig) == [] and cut_off(fig) == []
    # each colour bar's label and the scatter panel's y label beside it: 7 pt apart at the ci
    # scale, read as one; now at least a quarter of an inch
    labels = [ax.yaxis.label for ax in fig.axes if r"\log_{10} I" in ax.get_ylabel()]
    assert len(labels) == 6 and overlapping(fig, labels, gap=18.0) == []
