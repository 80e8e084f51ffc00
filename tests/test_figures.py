"""Each figure module re-plots from small synthetic tables (the columns the workflow writes)."""
import h5py
import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from solver.analysis.mhd_tests import write_maps
from solver.figures import (fig01_orszag_tang, fig02_orszag_tang_divb, fig03_blast,
                            fig04_blast_divb, figA1_shocktube_1b, sweep_sigma,
                            validation_gravity, validation_sedov, validation_sod)
from solver.figures.mhd_maps import map_grid


def write(path, **columns):
    pd.DataFrame(columns).to_csv(path, index=False)
    return path


def axis_texts(fig):
    """The axis labels, titles and drawn tick labels (major and minor) of every axes of
    ``fig``, colour bars and secondary axes included."""
    texts = []
    for ax in fig.axes + [c for a in fig.axes for c in a.child_axes]:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label]
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            ticks = axis.get_major_ticks() + axis.get_minor_ticks()
            texts += [label for t in ticks if lo <= t.get_loc() <= hi
                      for label in (t.label1, t.label2)]
    return [t for t in texts if t.get_visible() and t.get_text()]


def overlapping(fig, texts=None, gap=3.0):
    """The pairs of texts (default: axis_texts; or other artists, e.g. a legend) drawn closer
    than ``gap`` points or overlapping, named by their text (else their type); ``fig`` is drawn
    first (a closed figure on a new Agg canvas)."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    texts = axis_texts(fig) if texts is None else texts
    pad = 0.5 * gap * fig.dpi / 72.0  # pixels added on each side of each box
    boxes = [(t.get_text() if hasattr(t, "get_text") else type(t).__name__,
              t.get_window_extent(canvas.get_renderer()).padded(pad)) for t in texts]
    return [(a, b) for i, (a, box) in enumerate(boxes) for b, other in boxes[i + 1:]
            if box.overlaps(other)]


def cut_off(fig):
    """The axis_texts of ``fig`` drawn partly outside the figure."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    inside = fig.bbox.padded(0.5)
    boxes = [(t.get_text(), t.get_window_extent(canvas.get_renderer())) for t in axis_texts(fig)]
    return [text for text, box in boxes
            if not (inside.contains(*box.p0) and inside.contains(*box.p1))]


def sod_profile(path, n):
    x = np.linspace(-0.5, 0.5, n)
    rho = np.where(x < 0, 1.0, 0.125)
    P = np.where(x < 0, 1.0, 0.1)
    cols = {"x": x, "rho": rho, "vx": 0 * x, "P": P, "u": P / (0.4 * rho)}
    return write(path, **cols, **{f"{k}_exact": v for k, v in cols.items() if k != "x"},
                 time=np.full(n, 0.2))


def test_validation_sod(tmp_path):
    res = np.array([100, 200, 400, 24])
    l1 = write(tmp_path / "l1.csv", resolution=res, dimension=[1, 1, 1, 3],
               l1_rho=1.0 / res, l1_vx=2.0 / res, l1_P=1.5 / res)
    out = tmp_path / "fig" / "validation_sod.pdf"
    validation_sod.plot(profile=sod_profile(tmp_path / "p1.csv", 50),
                        profile_3d=sod_profile(tmp_path / "p3.csv", 20), l1=l1, out=out)
    assert out.stat().st_size > 0 and out.with_suffix(".png").stat().st_size > 0


def test_validation_sedov(tmp_path):
    r = np.linspace(0.01, 0.6, 100)
    rho = np.where(r < 0.35, 4 * (r / 0.35) ** 6, 1.0)
    prof = write(tmp_path / "prof.csv", r=r, rho=rho, v_r=0 * r, P=0 * r, rho_exact=rho,
                 v_exact=0 * r, P_exact=0 * r, time=np.full(r.size, 0.05))
    t = np.array([0.0125, 0.025, 0.0375, 0.05])
    rad = write(tmp_path / "rad.csv", time=t, r_shock=1.2 * t ** 0.4, r_exact=1.2 * t ** 0.4,
                rel_error=0 * t)
    en = write(tmp_path / "en.csv", time=np.r_[0, t], total_energy=np.ones(5),
               rel_error=np.zeros(5))
    out = tmp_path / "validation_sedov.pdf"
    validation_sedov.plot(profile=prof, radius=rad, energy=en, out=out)
    assert out.stat().st_size > 0 and out.with_suffix(".png").stat().st_size > 0


def maps_file(path, scheme, label, n=32):
    """A maps_t*.h5 as mhd_tests.maps_table writes it."""
    x = (np.arange(n) + 0.5) / n
    xx, yy = np.meshgrid(x, x)
    arrays = {"rho": 0.2 + 0.05 * np.sin(2 * np.pi * xx), "pmag": 0.1 * np.cos(np.pi * yy) ** 2,
              "alpha_B": xx * yy, "divb_error": -3 + xx, "x": x, "y": x}
    attrs = {"extent": np.array([0.0, 1.0, 0.0, 1.0]), "time": 1.0, "setup": "orszag_tang",
             "scheme": scheme, "label": label, "resolution": n, "n_particles": n * n,
             "total_mass": 0.2, "box_area": 1.0, "mean_log_divb_error": -2.5}
    write_maps(path, {"arrays": arrays, "attrs": attrs})
    return path


def reference_2d(path, n=40):
    faces = np.linspace(0.0, 1.0, n + 1)
    centres = 0.5 * (faces[1:] + faces[:-1])
    xx, yy = np.meshgrid(centres, centres)
    with h5py.File(path, "w") as f:
        f["x"], f["y"], f["x_faces"], f["y_faces"] = centres, centres, faces, faces
        f["rho"] = (0.2 + 0.1 * xx * yy).astype("f4")
        f["Pmag"] = (0.2 * xx).astype("f4")
        f.attrs["time"] = 1.0
    return path


SCHEMES = [("standard", "Standard"), ("pm05_cleaned", "PM05 cleaned"),
           ("tp13_cleaned", "TP13 cleaned")]


@pytest.mark.parametrize("module, reference", [
    (fig01_orszag_tang, True), (fig02_orszag_tang_divb, False), (fig03_blast, True),
    (fig04_blast_divb, False)])
def test_mhd_map_figures(tmp_path, module, reference):
    maps = [maps_file(tmp_path / f"{s}.h5", s, label) for s, label in SCHEMES]
    out = tmp_path / "fig" / f"{module.__name__.rsplit('.', 1)[-1]}.pdf"
    kwargs = {"reference": reference_2d(tmp_path / "ref.h5")} if reference else {}
    module.plot(maps=maps, out=out, **kwargs)
    assert out.stat().st_size > 0 and out.with_suffix(".png").stat().st_size > 0
    module.plot(maps=maps[:1], out=out, **kwargs)  # fewer schemes configured


def test_divergence_maps_are_drawn_in_the_papers_convention(tmp_path):
    """The divergence error row shows log10(h_G |div B|/|B|), h_G = 2h: the maps' + log10 2."""
    path = maps_file(tmp_path / "s.h5", "standard", "Standard")
    fig = map_grid([path], ["divb_error"])
    x = (np.arange(32) + 0.5) / 32
    assert np.allclose(fig.axes[0].images[0].get_array(), -3 + x[None, :] + np.log10(2.0))
    assert "h_{\\rm G} = 2h" in fig.axes[-1].get_ylabel()  # the colour bar


def test_figA1_shocktube_1b(tmp_path):
    x = np.linspace(-0.5, 0.5, 400)
    by = np.where(x < -0.1, 1.41, np.where(x < 0.03, 2.0, 0.56))
    with h5py.File(tmp_path / "ref.h5", "w") as f:
        f["x"], f["By"] = x, by
        f.attrs["time"] = 0.03
    profiles = []
    for scheme, _ in SCHEMES[1:]:
        profiles.append(write(tmp_path / f"{scheme}.csv", x=x[::4], rho=0 * x[::4],
                              vx=0 * x[::4], By=by[::4] * 1.01, rho_ref=0 * x[::4],
                              vx_ref=0 * x[::4], By_ref=by[::4], time=np.full(100, 0.03),
                              scheme=[scheme] * 100, resolution=np.full(100, 250)))
    l1 = write(tmp_path / "l1.csv", scheme=[s for s, _ in SCHEMES],
               label=[lab for _, lab in SCHEMES], resolution=[250] * 3, n_particles=[100] * 3,
               l1_rho=[0.1] * 3, l1_vx=[0.05] * 3, l1_By=[0.11, 0.11, 0.1])
    out = tmp_path / "figA1_shocktube_1b.pdf"
    fig = figA1_shocktube_1b.plot(profiles=profiles, reference=tmp_path / "ref.h5", l1=l1,
                                  out=out)
    assert out.stat().st_size > 0 and out.with_suffix(".png").stat().st_size > 0
    # the L1 table also has Standard, which is not plotted: only the plotted two are listed
    l1_text = [t.get_text() for t in fig.axes[0].texts if "L1(By)" in t.get_text()]
    assert l1_text == ["PM05 cleaned: L1(By) = 0.11\nTP13 cleaned: L1(By) = 0.1"]


def test_validation_gravity(tmp_path):
    t = np.linspace(0.0, 3.0, 31)
    ev = write(tmp_path / "evrard.csv", time=t, kinetic_energy=0.2 * t, thermal_energy=0.1 + t,
               potential_energy=-0.7 - 1.2 * t, total_energy=np.full(t.size, -0.6),
               total_rel_change=np.full(t.size, 1e-3))
    z = np.array([60.0, 30.0, 20.0, 10.0, 5.0, 3.0, 2.0, 1.5])  # the ci outputs
    zd = write(tmp_path / "zeldovich.csv", redshift=z, amplitude=2.0 / (1 + z),
               linear=2.0 / (1 + z), rel_error=np.zeros(z.size))
    fig = validation_gravity.plot(ev, zd, tmp_path / "validation_gravity.pdf")
    assert (tmp_path / "validation_gravity.png").stat().st_size > 0
    assert overlapping(fig) == []  # every output's 1 + z as a tick collided ("3.02.5")
    ticks = [t.get_text() for t in fig.axes[1].xaxis.get_ticklabels() if t.get_text()]
    assert {"3", "10", "50"} <= set(ticks)


def test_sweep_sigma(tmp_path):
    sigma = np.array([0.2, 0.5, 1.0, 2.0, 5.0])
    n = sigma.size
    table = pd.DataFrame({"setup": ["orszag_tang"] * n + ["cluster"] * n,
                          "sigma": np.r_[sigma, sigma],
                          "mean_log_divb_error": np.r_[-2.0 - 0.1 * sigma, -1.5 - 0.1 * sigma],
                          "magnetic_energy": np.r_[0.2 + 0.01 * sigma, [np.nan] * n],
                          "emag_erg_cm3": np.r_[[np.nan] * n, 1e-14 * (1 + 0.1 * sigma)],
                          "central_B_gauss": np.r_[[np.nan] * n, 1e-7 * (1 + 0.1 * sigma)]})
    path = tmp_path / "sigma_sweep.csv"
    table.to_csv(path, index=False)
    fig = sweep_sigma.plot(path, tmp_path / "sweep_sigma.pdf")
    assert (tmp_path / "sweep_sigma.png").stat().st_size > 0
    # 2 + 3 quantities: five panels, each with data (no empty grid slot)
    panels = [ax for ax in fig.get_axes() if ax.get_visible()]
    assert len(panels) == 5
    assert all(any(len(ln.get_xdata()) == n for ln in ax.get_lines()) for ax in panels)
    assert overlapping(fig) == []  # minor log tick labels of sigma collided
    # no gas inside 0.1 r200 (a ci halo): the panel says so instead of failing on a log axis
    table.loc[table["setup"] == "cluster", "central_B_gauss"] = np.nan
    table.to_csv(path, index=False)
    fig = sweep_sigma.plot(path, tmp_path / "sweep_sigma.pdf")
    panels = [ax for ax in fig.get_axes() if ax.get_visible()]
    assert [bool(ax.texts) for ax in panels] == [False] * 4 + [True]
    assert "no gas" in panels[-1].texts[0].get_text()
