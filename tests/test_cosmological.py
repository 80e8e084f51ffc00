"""Cosmological integration: an isolated uniform sphere of dark matter and gas in LCDM (WMAP5),
physical coordinates with the Hubble flow moved exactly and the peculiar motion stepped, from
z = 60 to 0; a Zel'dovich pancake for the peculiar motion's growth."""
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
    """The inner half of the sphere (by initial radius) follows a(t) of astropy's cosmology from
    z = 60 to 0 to 1e-4, the bound on the TreePM force bias (test_treepm.py), the only error
    left once the drift moves the Hubble flow exactly: measured -2.1e-5 at z = 0 (2026-12-18;
    -6.6e-4 with the physical-coordinate leapfrog before). The outer shells of the lattice
    sphere see less than the mean enclosed mass (their own shell counts half) and run ahead,
    as they must."""
    for path, z in zip(sphere, REDSHIFTS):
        with h5py.File(path) as f:
            assert f["Header"].attrs["Redshift"] == pytest.approx(z, abs=1e-9)
    assert np.all(np.abs(inner_expansion_error(sphere, REDSHIFTS)) < 1e-4)


def test_the_hubble_flow_is_exact_at_any_step(tmp_path):
    """The drift moves the Hubble flow exactly (timestep.drift) and the kicks carry only the
    peculiar acceleration, so the uniform sphere's expansion does not depend on the step: at
    max_dlna = 0.1, the longest allowed, the inner half follows a(t) to 1e-4 at z = 3 (measured
    -1.9e-6 at 0.05). The leapfrog of the full acceleration in physical coordinates, the
    integrator before 2026-12-18, missed by -4.9e-3 there at 0.05 (its error grew as
    max_dlna^2)."""
    errors = inner_expansion_error(run_sphere(tmp_path, [60.0, 3.0], max_dlna=0.1), [60.0, 3.0])
    assert abs(errors[-1]) < 1e-4


@pytest.mark.parametrize("run_names, steps", distinct(("max_dlna", "eta_grav")),
                         ids=[names for names, _ in distinct(("max_dlna", "eta_grav"))])
def test_every_cosmological_run_steps_as_the_accuracy_tests(run_names, steps):
    """No scale may run a cosmological simulation with longer steps than the accuracy tests pass
    with (a scale lowers the resolution, never the accuracy): max_dlna at most the default, at
    which the pancake's growth is converged (test below), eta_grav at most the Plummer
    equilibrium test's (tests/test_selfgravity.py: energy to 0.5%; leapfrog's error grows as
    dt^2, dt ~ sqrt(eta))."""
    pancake_steps, _ = resolve({"setup": "zeldovich"})
    plummer, _ = resolve({"setup": "plummer", "n_particles": 8192, "softening": 0.02})
    assert steps["max_dlna"] <= pancake_steps["max_dlna"], run_names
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


PANCAKE_REDSHIFTS = [60.0, 20.0, 5.0, 2.0, 1.5]


def pancake(out, resolution=24, **params):
    """A Zel'dovich plane wave of wavelength 10 Mpc/h (the sphere's radius) with shell crossing
    at z = 1, run to z = 1.5. Per later output: the displacement amplitude of the inner half
    (fitted with sin(k q)/k plus a uniform stretch q, which absorbs any error of the background
    expansion) over D(z)/D(z_c), minus 1; and the rms motion across the wave over the spacing."""
    from astropy import units as u

    from solver.cosmology import Cosmology
    from solver.setups import zeldovich
    p, setup = resolve({"setup": "zeldovich", "resolution": resolution, "gas": False,
                        "z_caustic": 1.0, "wavelength_mpc_h": 10.0, "z_end": 1.5,
                        "output_redshifts": PANCAKE_REDSHIFTS, "softening_fraction": 0.3,
                        **params})
    run(p, out, setup.make_state, log=lambda *_: None)
    cosmo = Cosmology()
    q, dq = zeldovich.comoving_lattice(p)
    inner = np.linalg.norm(q, axis=1) < 0.5 * np.linalg.norm(q, axis=1).max()
    k = 2 * np.pi / COSMO.to_code(p["wavelength_mpc_h"] / p["cosmology"]["h"] * u.Mpc)
    basis = np.stack([-np.sin(k * q[inner, 0]) / k, q[inner, 0]], axis=1)
    growth, across = [], []
    snapshots = sorted((out / "snapshots").glob("snap_*.h5"))[1:]
    for path, z in zip(snapshots, PANCAKE_REDSHIFTS[1:]):
        st, _ = read_snapshot(path)
        x = st.pos[np.argsort(st.ids)] * (1 + z)  # comoving, in lattice order
        amp = np.linalg.lstsq(basis, x[inner, 0] - q[inner, 0], rcond=None)[0][0]
        growth.append(amp / (cosmo.growth(z) / cosmo.growth(1.0)) - 1)
        across.append(np.sqrt(np.mean((x[inner, 1:] - q[inner, 1:]) ** 2)) / dq)
    return np.array(growth), np.array(across)


def test_zeldovich_pancake_follows_linear_growth(tmp_path):
    """For a planar perturbation the Zel'dovich solution is exact until shell crossing, so the
    pancake's amplitude follows D(z)/D(z_c). Measured at 24 cells across (12 particles a
    wavelength, k = k_Nyquist/6): -0.7%, -1.6%, -1.4%, -1.2% at z = 20, 5, 2, 1.5; a lattice's
    growth rate falls short of the fluid's by a few per cent at k/k_N ~ 0.2 (perturbed-lattice
    growth rates: Joyce et al. 2005, PRL), and the softening (0.3 of a spacing) slows the mode
    further: 3% is allowed. No motion across the wave beyond the lattice's own discreteness
    (measured 0.02 of the spacing)."""
    growth, across = pancake(tmp_path)
    assert np.all(np.abs(growth) < 0.03)
    assert np.all(across < 0.05)


def test_pancake_growth_is_converged_in_the_step(tmp_path):
    """The integration error of the peculiar motion, the one error that the step length in ln a
    sets now that the Hubble flow is exact: the pancake (16 cells across) at the default
    max_dlna and at twice it. Leapfrog's error grows as the step squared, so the error at the
    default is a third of the difference; it must stay below 0.1% of the linear growth, ten
    times below the lattice's own deficit (test above). Measured (2026-12-18, 24 across, the
    amplitude at z = 1.5 against 0.01): +0.04% at 0.025, +0.17% at 0.05; at 16 across, 0.05
    against 0.025 +0.18% (so 0.06% at 0.025), 0.025 against 0.0125 +0.02%."""
    max_dlna = resolve({"setup": "zeldovich"})[0]["max_dlna"]
    at_default, _ = pancake(tmp_path / "default", resolution=16)
    at_twice, _ = pancake(tmp_path / "twice", resolution=16, max_dlna=2 * max_dlna)
    assert np.all(np.abs(at_twice - at_default) / 3 < 1e-3)
