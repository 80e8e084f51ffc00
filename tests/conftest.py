import h5py
import numba
import numpy as np
import pandas as pd
import pytest

from solver.integrate import run
from solver.setups import resolve


@pytest.fixture(scope="module")
def serial():
    """One numba thread for a module's runs (``pytestmark = pytest.mark.usefixtures("serial")``).
    The results do not depend on the thread count (every kernel writes per particle), and at
    a few thousand particles a second thread gains little while the per-kernel thread wake-up
    it adds is multiplied on a shared, oversubscribed machine (Orszag-Tang at 64: 13 s with one
    thread, 43 s with two at load 3). test_mhd_operators.py keeps the default threads, so the
    parallel kernels are exercised."""
    n = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(n)


@pytest.fixture(scope="session")
def small_zoom():
    """(cfg, masks) of a small zoom: a 32^3 parent in a 96 Mpc/h box (solver/ics/build.py keys)
    and two nested level-0 masks, blobs of radius 3.2 and 2.1 cells off the centre."""
    cfg = dict(box_mpc_h=96.0, n_parent=32, seed=2, z_start=60.0, target_m200_msun=1e14,
               refine_r200=[3], factors={"standard": [2]}, search_radius=0.3,
               softening_fraction=0.025, B_comoving_gauss=1e-11, select_factors=[],
               select_radii=[], candidates=2, m200_tolerance=0.1, clean_r200=3.0,
               mask_dilation=1, merge_radius=1.0)
    c = np.arange(cfg["n_parent"]) + 0.5 - cfg["n_parent"] / 2
    x, y, z = np.meshgrid(c, c, c, indexing="ij")
    r = np.sqrt((x - 1) ** 2 + y ** 2 + z ** 2)
    return cfg, [r < 3.2, r < 2.1]


@pytest.fixture
def simulate(tmp_path):
    """simulate(setup=..., key=value, ...) -> (final snapshot dict, diagnostics DataFrame)."""
    def _simulate(name="run", **user):
        p, setup = resolve(user)
        out = tmp_path / name
        run(p, out, setup.make_state, log=lambda *_: None)
        return read(out / "final.h5"), pd.read_csv(out / "diagnostics.csv")
    return _simulate


def read(path):
    with h5py.File(path, "r") as f:
        snap = {k: f["PartType0"][k][...] for k in f["PartType0"]}
        snap["Time"] = f["Header"].attrs["Time"]
        snap["Gamma"] = f["Header"].attrs["Gamma"]
    snap["Pressure"] = (snap["Gamma"] - 1.0) * snap["Density"] * snap["InternalEnergy"]
    return snap


def energy_drift(diag):
    e = diag["total_energy"].to_numpy()
    return np.abs(e - e[0]).max() / abs(e[0])
