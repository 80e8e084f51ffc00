"""The 3D Orszag-Tang slab (orszag_tang with dimension 3, the setup of
benchmarks/bench_orszag_tang_3d.py): its close-packed lattice, and that the slab evolves the
2D vortex, conserving momentum and energy."""
import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

from solver.integrate import run
from solver.params import ParamError
from solver.setups import resolve
from tests.conftest import energy_drift, read

pytestmark = pytest.mark.usefixtures("serial")  # tests/conftest.py


def slab(resolution, **extra):
    p, setup = resolve({"setup": "orszag_tang", "dimension": 3, "resolution": resolution,
                        "scheme": "tp13_cleaned", **extra})
    return p, setup


def test_slab_is_a_close_packed_lattice():
    """64 across: Phantom's 64 x 74 x 24 = 113,664 particles; every particle has its 12 nearest
    neighbours at dx (to the 0.1% by which 74 rows stretch sqrt(3)/2 dx to fill the unit
    square) and the next at sqrt(2) dx, and 55 neighbours inside 2h at hfact 1.2 (the
    expected 4/3 pi (2.4)^3 / sqrt(2) = 41 per dx^3 volume... is 57.9 per particle volume;
    the fcc lattice's discrete shells give 55, Phantom's figure)."""
    p, setup = slab(64)
    st = setup.make_state(p)
    assert st.n == 64 * 74 * 24
    tree = cKDTree(st.pos, boxsize=st.box.size)
    d, _ = tree.query(st.pos, k=14)
    dx = 1.0 / 64
    assert np.allclose(d[:, 1:13], dx, rtol=2e-3)
    assert np.allclose(d[:, 13], np.sqrt(2.0) * dx, rtol=2e-3)
    counts = tree.query_ball_point(st.pos[::97], 2.0 * st.h[0], return_length=True) - 1
    assert np.all(counts == 54)
    rho = 25.0 / (36.0 * np.pi)
    assert st.mass.sum() == pytest.approx(rho * np.prod(st.box.size), rel=1e-12)


def test_layers_and_dimension_are_checked():
    with pytest.raises(ParamError, match="'layers' = 10"):
        slab(16, layers=10)
    with pytest.raises(ParamError, match="'dimension' = 1 is not allowed for orszag_tang"):
        p, setup = resolve({"setup": "orszag_tang", "dimension": 1})
        setup.make_state(p)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The slab and the 2D vortex at 32 across to t = 0.25 (tp13_cleaned)."""
    out = {}
    for dim in (2, 3):
        base = tmp_path_factory.mktemp(f"ot{dim}d")
        p, setup = resolve({"setup": "orszag_tang", "dimension": dim, "resolution": 32,
                            "layers": 12, "scheme": "tp13_cleaned", "t_end": 0.25,
                            "output_times": [0.25], "n_diagnostics": 5})
        run(p, base, setup.make_state, log=lambda *_: None)
        out[dim] = read(base / "final.h5"), pd.read_csv(base / "diagnostics.csv")
    return out


def test_slab_conserves_momentum_and_energy(runs):
    """Pairwise-antisymmetric forces: momentum to round-off (measured 1e-16 of the sum of
    |m v|); total energy to the time-integration error, measured 2e-4 over 0.25 (the 2D run
    at this resolution: the same order); bound 2e-3."""
    snap, diag = runs[3]
    scale = np.sum(snap["Masses"][:, None] * np.abs(snap["Velocities"]))
    mom = diag[["momentum_x", "momentum_y", "momentum_z"]].to_numpy()
    assert np.abs(mom).max() < 1e-12 * scale
    assert energy_drift(diag) < 2e-3


def test_slab_evolves_the_two_dimensional_vortex(runs):
    """The slab is the 2D problem extruded: v_z and B_z stay at the level the fcc stacking's
    asymmetry seeds (measured |v_z| <= 1e-3 of |v|max), and the kinetic and magnetic energies per
    unit area follow the 2D run's (measured within 0.5% at t = 0.25, where the shocks have
    formed; the lattices differ, a 3D kernel sums over 12 layers, so the two are different
    discretisations of one flow; bound 3%)."""
    s3, d3 = runs[3]
    s2, d2 = runs[2]
    vmax = np.abs(s3["Velocities"]).max()
    assert np.abs(s3["Velocities"][:, 2]).max() < 1e-2 * vmax
    assert np.abs(s3["MagneticField"][:, 2]).max() < 1e-2 * np.abs(s3["MagneticField"]).max()
    thickness = 12 * np.sqrt(2.0 / 3.0) / 32
    for col in ("kinetic_energy", "magnetic_energy"):
        assert d3[col].iloc[-1] / thickness == pytest.approx(d2[col].iloc[-1], rel=0.03), col
