"""Self-gravitating runs through the whole integrator (block timesteps, tree gravity): a Plummer
sphere in equilibrium and the Evrard (1988) collapse."""
import numpy as np
import pytest

from solver.io import read_snapshot
from solver.setups.plummer import T_CROSS


def lagrangian_radii(pos, mass, fractions=(0.1, 0.5, 0.9)):
    r = np.linalg.norm(pos - np.average(pos, axis=0, weights=mass), axis=1)
    order = np.argsort(r)
    cum = np.cumsum(mass[order]) / mass.sum()
    return np.interp(fractions, cum, r[order])


def test_plummer_sphere_stays_in_equilibrium(simulate, tmp_path):
    """N = 8192, 5 crossing times (10 until 2026-12-18, halved for the CI's 25 minutes: a biased
    force or integrator shows within a few crossing times). Lagrangian radii (10, 50, 90% of the
    mass): the sampling noise of a radius is dln r = (dln M/dln r)^-1 sqrt(X (1 - X)/N)/X, 1.4%, 1.0% and 1.9% at N = 8192
    (the slope 3/(1 + r^2/a^2) of the Plummer M(r)); a radius at a later time is an independent
    sample as orbits phase-mix, so the changes scatter by sqrt(2) of that, and 5% is 2.6 sigma
    at 90%. Two-body relaxation (t_rh ~ 0.1 N/ln(0.4 N) t_cross ~ 100 t_cross) is negligible.
    Energy: leapfrog with eta = 0.025 and 0.3% rms tree force errors conserve E to 0.5%."""
    _, diag = simulate(setup="plummer", n_particles=8192, softening=0.02, t_end=5 * T_CROSS,
                       output_times=[k * T_CROSS for k in range(6)])
    snaps = sorted((tmp_path / "run" / "snapshots").glob("snap_*.h5"))
    assert len(snaps) == 6
    first, _ = read_snapshot(snaps[0])
    r0 = lagrangian_radii(first.pos, first.mass)
    for path in snaps[1:]:
        st, _ = read_snapshot(path)
        assert st.time == pytest.approx(T_CROSS * snaps.index(path), rel=1e-9)
        np.testing.assert_allclose(lagrangian_radii(st.pos, st.mass), r0, rtol=0.05)
    e = diag["total_energy"].to_numpy()
    assert e[0] == pytest.approx(-0.25, rel=0.03)  # Henon units, minus the softening/cut offset
    assert np.abs(e - e[0]).max() / abs(e[0]) < 5e-3
    assert diag["timebin_max"].iloc[-1] > diag["timebin_min"].iloc[-1]  # block steps in use


def test_evrard_collapse(simulate):
    """Evrard (1988), 2176 particles (resolution 16), t = 0 to 3 with block timesteps.

    Total energy: the issue asks 1%; measured 0.19% (a uniform step of 0.003 gives 0.12%: the
    rest is the block-step asymmetry of the pair forces). The shape of the standard energy curves
    (Evrard 1988 fig. 2; Springel 2005 fig. 11): kinetic energy peaks near t = 0.9 before the
    bounce, thermal energy peaks near t = 1.2 at ~25x its initial value, and the settled core
    is near virial equilibrium, 2 K + 2 U + W = 0 (gamma = 5/3), at t = 3: measured 4% of |W|
    (the envelope still expands), allowed 10%."""
    _, d = simulate(setup="evrard", resolution=16)
    e = d["total_energy"].to_numpy()
    assert np.abs(e - e[0]).max() / abs(e[0]) < 0.01
    assert e[0] == pytest.approx(0.05 - 2.0 / 3.0, rel=0.03)  # W = -2/3 GM^2/R, less softening
    t = d["time"].to_numpy()
    assert 0.75 < t[d["kinetic_energy"].idxmax()] < 1.05
    assert 1.0 < t[d["thermal_energy"].idxmax()] < 1.4
    assert 20 < d["thermal_energy"].max() / d["thermal_energy"].iloc[0] < 32
    last = d.iloc[-1]
    virial = 2 * last["kinetic_energy"] + 2 * last["thermal_energy"] + last["potential_energy"]
    assert abs(virial) < 0.1 * abs(last["potential_energy"])
