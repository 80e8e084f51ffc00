"""Cosmological integration: an isolated uniform sphere of dark matter and gas in LCDM (WMAP5),
physical coordinates with the Hubble flow and the Lambda term, from z = 60 to 0."""
import h5py
import numpy as np
import pytest

from solver.integrate import run
from solver.io import read_snapshot
from solver.setups import resolve
from solver.units import COSMO
from tests.scales import distinct

REDSHIFTS = [60.0, 10.0, 3.0, 1.0, 0.0]
SPHERE = {"setup": "zeldovich", "resolution": 16, "scheme": "control", "B_comoving_gauss": 1e-11,
          "softening_fraction": 0.6}


def run_sphere(out, redshifts=REDSHIFTS, **params):
    """The snapshots of the uniform sphere run to redshifts[-1] (SPHERE, with params)."""
    p, setup = resolve({**SPHERE, "output_redshifts": redshifts, "z_end": redshifts[-1],
                        **params})
    run(p, out, setup.make_state, log=lambda *_: None)
    return sorted((out / "snapshots").glob("snap_*.h5"))


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    return run_sphere(tmp_path_factory.mktemp("sphere"))


def _by_id(st):
    order = np.argsort(st.ids)
    return st.pos[order], st.B[order], order < st.n_gas


def inner_expansion_error(snapshots, redshifts):
    """Per later snapshot, the mean radial growth of the sphere's inner half (by initial radius)
    against (1 + z_0) / (1 + z), minus 1."""
    first, _ = read_snapshot(snapshots[0])
    r0 = np.linalg.norm(_by_id(first)[0], axis=1)
    inner = r0 < 0.5 * r0.max()
    errors = []
    for path, z in zip(snapshots[1:], redshifts[1:]):
        st, _ = read_snapshot(path)
        growth = np.linalg.norm(_by_id(st)[0], axis=1) / r0
        errors.append(np.mean(growth[inner]) / ((1 + redshifts[0]) / (1 + z)) - 1)
    return np.array(errors)


def test_uniform_sphere_expands_with_a(sphere):
    """The inner half of the sphere (by initial radius) follows a(t) of astropy's cosmology to
    0.1% (the issue's figure) from z = 60 to 0: measured -6.6e-4 at z = 0 (2026-12-18), nearly
    all of it the leapfrog's error in the Hubble flow at steps of 0.01 in ln a (it scales as
    the square: test below); the tree's relative opening criterion adds a bias of 7e-5. The
    outer shells of the lattice sphere see less than the mean enclosed mass (their own shell
    counts half) and run ahead, as they must."""
    for path, z in zip(sphere, REDSHIFTS):
        with h5py.File(path) as f:
            assert f["Header"].attrs["Redshift"] == pytest.approx(z, abs=1e-9)
    assert np.all(np.abs(inner_expansion_error(sphere, REDSHIFTS)) < 1e-3)


def test_longer_steps_fail_the_expansion_test(tmp_path):
    """The expansion error is the leapfrog's in the Hubble flow (physical coordinates), so it
    grows as max_dlna^2: at z = 0 measured -6.6e-4 / -2.6e-3 / -1.6e-2 for 0.01 / 0.02 / 0.05
    (the ci scale's setting until 2026-12-18), and at z = 3 -2.0e-4 / -8.1e-4 / -4.9e-3. So the
    test above fails for any step much longer than the default: 0.05 misses its bound by z = 3."""
    errors = inner_expansion_error(run_sphere(tmp_path, [60.0, 3.0], max_dlna=0.05), [60.0, 3.0])
    assert errors[-1] < -2e-3


@pytest.mark.parametrize("run_names, steps", distinct(("max_dlna", "eta_grav")),
                         ids=[names for names, _ in distinct(("max_dlna", "eta_grav"))])
def test_every_cosmological_run_steps_as_the_accuracy_tests(run_names, steps):
    """No scale may run a cosmological simulation with longer steps than the accuracy tests pass
    with (a scale lowers the resolution, never the accuracy): max_dlna at most the expansion
    test's (its error grows as max_dlna^2, test above), eta_grav at most the Plummer
    equilibrium test's (tests/test_selfgravity.py: energy to 0.5%; leapfrog's error grows as
    dt^2, dt ~ sqrt(eta))."""
    expansion, _ = resolve({**SPHERE, "output_redshifts": REDSHIFTS})
    plummer, _ = resolve({"setup": "plummer", "n_particles": 8192, "softening": 0.02})
    assert steps["max_dlna"] <= expansion["max_dlna"], run_names
    assert steps["eta_grav"] <= plummer["eta_grav"], run_names


def test_frozen_in_field_scales_as_a_minus_2(sphere):
    """The seed field B_x = 1e-11 G comoving: in a uniformly expanding gas B a^2 stays constant
    (flux freezing, div v = 3H; the control scheme has no resistivity or cleaning). 1%: the
    inner gas's density follows the mean to the 0.1% of the expansion test, and B ~ rho^(2/3)."""
    first, _ = read_snapshot(sphere[0])
    pos0, b0, gas = _by_id(first)
    inner = gas & (np.linalg.norm(pos0, axis=1) < 0.5 * np.linalg.norm(pos0, axis=1).max())
    assert np.mean(b0[gas, 0]) * COSMO.magnetic_field_gauss == pytest.approx(1e-11 * 61 ** 2)
    for path, z in zip(sphere[1:], REDSHIFTS[1:]):
        st, _ = read_snapshot(path)
        b = _by_id(st)[1]
        ratio = b[inner, 0] / b0[inner, 0] * ((1 + REDSHIFTS[0]) / (1 + z)) ** 2
        assert abs(np.mean(ratio) - 1) < 0.01


def test_cosmological_snapshot_header(sphere):
    with h5py.File(sphere[-1]) as f:
        hdr = f["Header"].attrs
        assert hdr["ScaleFactor"] == pytest.approx(1.0)
        assert (hdr["HubbleParam"], hdr["Omega0"], hdr["OmegaBaryon"]) == (0.72, 0.26, 0.044)
        assert hdr["OmegaLambda"] == pytest.approx(0.74)
        assert list(hdr["NumPart_Total"][:2]) == [2176, 2176]
        units = f["Units"].attrs
        assert units["UnitLength_in_cm"] == pytest.approx(3.0856775814913673e21)
        assert units["UnitMagneticField_in_gauss"] == pytest.approx(COSMO.magnetic_field_gauss)
        assert f["PartType1/Softening"].shape == (2176,)


def test_zeldovich_pancake_follows_linear_growth(tmp_path):
    """A plane wave of wavelength 10 Mpc/h (the sphere's radius) with shell crossing at z = 1:
    for a planar perturbation the Zel'dovich solution is exact until shell crossing, so the
    displacement amplitude of the inner half (fitted with sin(k q)/k plus a uniform stretch q,
    which absorbs any error of the background expansion) follows D(z)/D(z_c). Measured at 24
    cells across (12 particles a wavelength, k = k_Nyquist/6): -0.7%, -1.6%, -1.4%, -1.2% at
    z = 20, 5, 2, 1.5; a lattice's growth rate falls short of the fluid's by a few per cent at
    k/k_N ~ 0.2 (perturbed-lattice growth rates: Joyce et al. 2005, PRL), and the softening
    (0.3 of a spacing) slows the mode further: 3% is allowed."""
    from astropy import units as u

    from solver.cosmology import Cosmology
    from solver.setups import zeldovich
    redshifts = [60.0, 20.0, 5.0, 2.0, 1.5]
    p, setup = resolve({"setup": "zeldovich", "resolution": 24, "gas": False, "z_caustic": 1.0,
                        "wavelength_mpc_h": 10.0, "z_end": 1.5, "output_redshifts": redshifts,
                        "softening_fraction": 0.3})
    run(p, tmp_path, setup.make_state, log=lambda *_: None)
    cosmo = Cosmology()
    q, dq = zeldovich.comoving_lattice(p)
    inner = np.linalg.norm(q, axis=1) < 0.5 * np.linalg.norm(q, axis=1).max()
    k = 2 * np.pi / COSMO.to_code(p["wavelength_mpc_h"] / p["cosmology"]["h"] * u.Mpc)
    basis = np.stack([-np.sin(k * q[inner, 0]) / k, q[inner, 0]], axis=1)
    for path, z in zip(sorted((tmp_path / "snapshots").glob("snap_*.h5"))[1:], redshifts[1:]):
        st, _ = read_snapshot(path)
        x = st.pos[np.argsort(st.ids)] * (1 + z)  # comoving, in lattice order
        amp = np.linalg.lstsq(basis, x[inner, 0] - q[inner, 0], rcond=None)[0][0]
        assert amp == pytest.approx(cosmo.growth(z) / cosmo.growth(1.0), rel=0.03)
        # no motion across the wave beyond the lattice's own discreteness (measured 0.02 dq)
        assert np.sqrt(np.mean((x[inner, 1:] - q[inner, 1:]) ** 2)) < 0.05 * dq
