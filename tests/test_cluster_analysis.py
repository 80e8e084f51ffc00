"""The cluster tables (solver/analysis/cluster.py) on synthetic snapshots with known answers: an
NFW halo of known M200 in a uniform field of known energy density, followed to an earlier output
where it sits elsewhere."""
import numpy as np
import pytest

from solver import io
from solver.analysis import cluster
from solver.cosmology import WMAP5, Cosmology
from solver.setups.cosmological_ics import ETA_CONSTANT
from solver.state import Box, State
from solver.units import COSMO

COSMO_ = Cosmology()
C_NFW, M200 = 5.0, 1.5e4  # concentration, M200 in 1e10 Msun
B_CODE = 1e-3  # uniform field along x, code units
DIVB_RATIO = 0.01  # h |div B| / |B| of every particle: eps_B = -2


def _r200(z):
    return (3 * M200 / (4 * np.pi * 200 * COSMO_.rho_crit(z))) ** (1 / 3)


def _nfw_radii(rng, n, r200):
    """Radii out to r200 drawn from the NFW enclosed mass (inverted numerically)."""
    x = np.linspace(1e-4, 1, 4000)
    m = np.log(1 + C_NFW * x) - C_NFW * x / (1 + C_NFW * x)
    return np.interp(rng.uniform(0, m[-1], n), m, x) * r200


def _directions(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1)[:, None]


def _snapshot(path, z, centre, scheme, seed):
    """Dark matter: an NFW halo of M200 (2e5 particles inside r200) about ``centre``; gas: a
    uniform sphere of radius 2 r200 at 5 rho_200 (a density that keeps the halo's M200 within
    the gas's share), in a uniform field with the divergence error DIVB_RATIO."""
    rng = np.random.default_rng(seed)
    r200 = _r200(z)
    n_dm, n_gas = 200_000, 60_000
    rho_gas = 5 * 200 * COSMO_.rho_crit(z) * 0.01
    r_gas = 2 * r200
    m_gas = rho_gas * 4 / 3 * np.pi * r_gas ** 3 / n_gas
    # the halo's DM carries M200 minus the gas inside r200
    m_dm = (M200 - rho_gas * 4 / 3 * np.pi * r200 ** 3) / n_dm
    st = State.allocate(n_gas + n_dm, Box.make(3, [-1e5] * 3, [1e5] * 3, False), 5 / 3,
                        n_gas=n_gas)
    st.pos[:n_gas] = centre + _directions(rng, n_gas) * (r_gas * rng.uniform(
        0, 1, n_gas) ** (1 / 3))[:, None]
    st.pos[n_gas:] = centre + _directions(rng, n_dm) * _nfw_radii(rng, n_dm, r200)[:, None]
    st.mass[:n_gas], st.mass[n_gas:] = m_gas, m_dm
    g = st.gas
    st.rho[g] = rho_gas
    st.h[g] = 1.2 * (m_gas / rho_gas) ** (1 / 3)
    st.u[g] = 1e4
    st.B[g, 0] = B_CODE
    st.divB[g] = DIVB_RATIO * B_CODE / st.h[g]
    st.alpha_B[g] = 0.2
    st.ids[:] = np.arange(1, st.n + 1)
    params = {"scheme": scheme, "gravity": True, "cosmology": dict(WMAP5),
              "eta": COSMO.to_code(ETA_CONSTANT)}
    io.write_snapshot(path, st, params, units=COSMO.snapshot_attrs,
                      header=COSMO_.snapshot_attrs(z))
    return st


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("cluster")
    (d / "snapshots").mkdir()
    final = _snapshot(d / "final.h5", 0.0, np.array([1000.0, -500.0, 200.0]), "pm05_cleaned", 1)
    _snapshot(d / "snapshots/snap_0001.h5", 0.5, np.array([400.0, -900.0, 0.0]), "pm05_cleaned",
              1)  # the same particles (IDs), elsewhere at z = 0.5
    return d, final


def test_history_follows_the_progenitor_with_known_m200_and_field(run):
    d, _ = run
    hist = cluster.history_table(d / "final.h5", d / "snapshots")
    assert list(hist["redshift"]) == [0.5, 0.0]
    for z, row in zip((0.5, 0.0), hist.itertuples()):
        # M200 from 2e5 NFW particles: Poisson 0.22% on the count inside r200, so 1% is > 4 sigma
        assert row.m200_msun == pytest.approx(M200 * 1e10, rel=0.01)
        assert row.r200_kpc == pytest.approx(_r200(z), rel=0.004)
        # B^2/8pi in erg/cm^3 over the gas's share of the sphere: the gas fills it, its 15 000
        # particles inside r200 give the volume to 0.8% (Poisson), so 3%
        emag = (B_CODE * COSMO.magnetic_field_gauss) ** 2 / (8 * np.pi)
        assert row.emag_erg_cm3 == pytest.approx(emag, rel=0.03)
        assert row.mean_log_divb_error == pytest.approx(-2.0, abs=1e-9)
    assert hist["centre_x_kpc"].iloc[0] == pytest.approx(400.0, abs=10.0)  # z = 0.5


def test_profiles_give_the_field_and_the_applied_resistivity(run):
    d, st = run
    prof = cluster.profiles_table(d / "final.h5")
    full = prof.dropna()
    assert len(full) > 15
    np.testing.assert_allclose(full["B_gauss"], B_CODE * COSMO.magnetic_field_gauss, rtol=1e-12)
    np.testing.assert_allclose(full["mean_log_divb_error"], -2.0, atol=1e-9)
    # PM05: the eta the artificial term applies (exact on a lattice: test_mhd_operators), in
    # cm^2/s. Here about alpha_B v_M h/2 with the snapshot's h: the gas is random, not relaxed,
    # so the density pass's h follows its Poisson clumps and the pairs' geometry is not a
    # lattice's (1.12 on the hexagonal one); measured 0.85-0.92 in the shells of >= 100
    # particles, bound 0.75-1.25
    v_sig = np.sqrt(5 / 3 * 2 / 3 * 1e4 + B_CODE ** 2 / st.rho[0])
    eta = 0.5 * 0.2 * v_sig * st.h[0] * cluster.DIFFUSIVITY_CGS
    ratio = full["eta_cm2_s"][full["n_gas"] >= 100] / eta
    assert ratio.between(0.75, 1.25).all(), ratio
    assert prof["r_over_r200"].iloc[-1] > 1


def test_constant_scheme_applies_the_papers_eta(tmp_path):
    _snapshot(tmp_path / "final.h5", 0.0, np.zeros(3), "constant", 2)
    prof = cluster.profiles_table(tmp_path / "final.h5").dropna()
    np.testing.assert_allclose(prof["eta_cm2_s"], 6.4e27, rtol=1e-9)


def test_slice_through_the_centre(run):
    d, _ = run
    sl = cluster.slices_table(d / "final.h5", pixels=32, width_kpc=1000.0)
    a = sl["arrays"]
    assert a["rho_msun_kpc3"].shape == (32, 32)
    np.testing.assert_allclose(a["B_gauss"], B_CODE * COSMO.magnetic_field_gauss, rtol=1e-9)
    np.testing.assert_allclose(a["divb_error"], -2.0, atol=1e-9)
    assert sl["attrs"]["m200_msun"] == pytest.approx(M200 * 1e10, rel=0.01)
