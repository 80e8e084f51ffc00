"""The 3D Orszag-Tang slab (orszag_tang with dimension 3, the setup of
benchmarks/bench_orszag_tang_3d.py): its close-packed lattice, and that the slab evolves the
2D vortex, conserving momentum and energy."""
import numpy as np
import pandas as pd
import pytest
from scipy.spatial import cKDTree

from solver import integrate
from solver.integrate import Simulation, run
from solver.params import ParamError
from solver.setups import resolve
from tests.conftest import energy_drift, read

pytestmark = pytest.mark.usefixtures("serial")  # tests/conftest.py


def slab(resolution, **extra):
    p, setup = resolve({"setup": "orszag_tang", "dimension": 3, "resolution": resolution,
                        "scheme": "tp13_cleaned", **extra})
    return p, setup


def test_slab_is_a_close_packed_lattice():
    """64 across: Phantom's 64 x 74 x 24 = 113,664 particles. Every particle has its 12 nearest
    neighbours at dx and the next 6 at sqrt(2) dx (to the 0.1% by which 74 rows stretch the
    sqrt(3)/2 dx row spacing to fill the unit square), and 2h = 2.4 (dx^3/sqrt 2)^(1/3) =
    2.14 dx at hfact 1.2 holds the fcc shells at 1, sqrt 2, sqrt 3 and 2 dx: 12 + 6 + 24 + 12
    = 54 neighbours (55 with the particle itself, Phantom's count)."""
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
    with pytest.raises(ParamError, match="'layers' = 9"):
        slab(16, layers=9)
    with pytest.raises(ParamError, match="'dimension' = 1 is not allowed for orszag_tang"):
        p, setup = resolve({"setup": "orszag_tang", "dimension": 1})
        setup.make_state(p)


def test_prediction_on_demand_is_exact(monkeypatch):
    """Between a particle's kicks only the active gas and their list neighbours get predicted
    v, u, B and psi (Simulation._predict). On a slab with a heated column (u x 256, so its
    steps are 16x shorter and a small part of the slab is active on most substeps) the state
    after a few of the column's steps is bit for bit that of a run that predicts every
    particle on every substep: nothing reads a predicted value it did not bring up to date."""
    def evolve():
        p, setup = slab(16, layers=12)
        st = setup.make_state(p)
        st.u[(st.pos[:, 0] - 0.5) ** 2 + (st.pos[:, 1] - 0.5) ** 2 < 0.002] *= 256.0
        sim = Simulation(st, p)
        sim.initialise()
        sim.advance_to(0.05)
        return sim, st.arrays, np.argsort(st.ids)

    sparse = []
    members = integrate.members
    monkeypatch.setattr(integrate, "members", lambda *a: sparse.append(1) or members(*a))
    sim, on_demand, order = evolve()
    assert len(sparse) >= 5  # measured: 8 of the 20 steps have under a quarter of the gas active
    monkeypatch.setattr(integrate, "members", lambda *a: np.arange(a[-1].shape[0]))
    _, every, order_every = evolve()
    for name in ("pos", "vel", "u", "B", "psi", "rho", "h", "alpha", "alpha_B", "divB"):
        assert np.array_equal(on_demand[name][order], every[name][order_every]), name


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
    """Momentum: the pair forces are antisymmetric, but the Borve term (-B div B) and the
    individual timesteps (a particle feels a neighbour's predicted state without giving it the
    reaction at that time) are not, so it is conserved to their size, not to round-off:
    measured 8.5e-11 of the sum of |m v|; bound 1e-8. Total energy to the time-integration
    error; bound 2e-3 (measured values in the assertion messages)."""
    snap, diag = runs[3]
    scale = np.sum(snap["Masses"][:, None] * np.abs(snap["Velocities"]))
    mom = diag[["momentum_x", "momentum_y", "momentum_z"]].to_numpy()
    assert np.abs(mom).max() < 1e-8 * scale, np.abs(mom).max() / scale
    assert energy_drift(diag) < 2e-3, energy_drift(diag)


def test_slab_evolves_the_two_dimensional_vortex(runs):
    """The slab is the 2D problem extruded, at t = 0.25 (the shocks have formed):
    - the kinetic and magnetic energies per unit area follow the 2D run's: measured +1.1% and
      -3.2%. For scale, the 2D run's own change from 32 to 64 across is -0.5% and +48% (the
      field energy is set by the resistivity, which falls with h), so the slab is the same flow
      at the same resolution; bounds 2% and 5%;
    - motion across the slab stays particle noise: rms v_z / rms |v| measured 0.045 (seeded
      by the stacking, which is not mirror-symmetric in z, and grown in the shocks; the same
      with 12 or 24 layers); bound 0.1."""
    s3, d3 = runs[3]
    d2 = runs[2][1]
    v = s3["Velocities"]
    assert np.sqrt(np.mean(v[:, 2] ** 2) / np.mean(np.sum(v ** 2, axis=1))) < 0.1
    thickness = 12 * np.sqrt(2.0 / 3.0) / 32
    for col, rel in (("kinetic_energy", 0.02), ("magnetic_energy", 0.05)):
        assert d3[col].iloc[-1] / thickness == pytest.approx(d2[col].iloc[-1], rel=rel), col
