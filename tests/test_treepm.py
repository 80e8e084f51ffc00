"""TreePM gravity (solver/pm.py + the short-range walk of solver/gravity.py): the split kernel's
closed forms, short + long = Newton for a pair, the mesh's long-range force against direct
summation of the long-range kernel, the combined force on clustered matter and its radial bias
on the homogeneous sphere of cosmological initial conditions, and the same bias test applied to
every cosmological run the scale files configure."""
import math

import numpy as np
import pytest
from scipy.special import erf, erfc

from solver.gravity import (GravityTree, SERIES, SUPPORT, _short_pair, direct_summation,
                            long_range_pair, _EXP7, spline_pair, split_terms)
from solver.pm import MeshGravity
from solver.setups import resolve
from solver.units import COSMO
from tests.scales import distinct
from tests.test_gravity import plummer, rel_err, two_species_plummer


def test_split_terms_against_scipy():
    """f0..f3 of the erfc split from the vectorisable closed form: Abramowitz & Stegun 7.1.26
    bounds erfc's absolute error by 1.5e-7, and the exponential's polynomial power adds < 1e-9;
    1/r from the shared division to round-off."""
    u = np.linspace(1e-3, 4.5, 20001)
    e = np.exp(-u * u) / np.sqrt(np.pi)
    ref = np.empty((u.size, 4))
    ref[:, 0] = erfc(u)
    ref[:, 1] = ref[:, 0] + 2 * u * e
    ref[:, 2] = ref[:, 1] + 4 / 3 * u ** 3 * e
    ref[:, 3] = ref[:, 2] + 8 / 15 * u ** 5 * e
    got = np.array([split_terms(x * x, 1.0) for x in u])
    assert np.abs(got[:, 1:] - ref).max() < 1.5e-7
    assert np.abs(got[:, 0] * u - 1.0).max() < 1e-15
    # the exponential alone: the 32nd power of _EXP7's polynomial at -u^2/32
    e32 = np.polynomial.polynomial.polyval(-u * u / 32, _EXP7) ** 32
    assert np.abs(e32 / np.exp(-u * u) - 1.0).max() < 1e-9


@pytest.mark.parametrize("h", [0.0, 0.3])
def test_short_plus_long_is_the_softened_newtonian_pair(h):
    """For r from 0.01 to 6 r_s, outside and inside the softening support h: the short-range
    pair of the walk plus the long-range kernel of the mesh is spline_pair, to the closed
    form's 1.5e-7 of the Newtonian value (the long part itself is exact)."""
    rs = 1.0
    for r in np.linspace(0.01, 6.0, 300):
        fac, pot = _short_pair(r * r, h, rs, 0.5 / rs)
        lfac, lpot = long_range_pair(r, rs)
        nfac, npot = spline_pair(r * r, h)
        assert fac + lfac == pytest.approx(nfac, rel=2e-7, abs=2e-7 / r ** 3)
        assert pot + lpot == pytest.approx(npot, rel=2e-7, abs=2e-7 / r)
    # the long-range kernel's finite centre: force r/(6 sqrt(pi) r_s^3), potential 1/(sqrt(pi) r_s)
    assert long_range_pair(1e-6, rs)[0] == pytest.approx(1 / (6 * math.sqrt(math.pi)), rel=1e-9)
    assert long_range_pair(0.0, rs)[1] == pytest.approx(1 / math.sqrt(math.pi), rel=1e-12)
    assert long_range_pair(0.0999, rs)[0] == pytest.approx(long_range_pair(0.1001, rs)[0],
                                                           rel=1e-3)  # series meets closed form


def test_walk_sums_softened_pairs_as_short_pair():
    """The walk's leaf pairs with softenings up to r_s, opening every node (theta = 1e-3): equal
    to the sum of _short_pair over every pair, to round-off of the summation order, both where
    the long-range kernel inside the softening comes from its series (u < SERIES) and where from
    its closed form (the walk's vectorised and scalar passes)."""
    rng = np.random.default_rng(7)
    n, rs = 300, 1.0
    pos = rng.random((n, 3))
    eps = rng.uniform(0.005, 0.1, n)
    mass = rng.uniform(0.5, 1.5, n) / n
    tree = GravityTree()
    tree.build(pos, mass, eps)
    acc, phi = tree.field(theta=1e-3, split=rs)
    h = SUPPORT * eps
    ref = np.zeros((n, 3))
    ref_phi = np.zeros(n)
    soft_u = []
    for i in range(n):
        for j in range(n):
            if i != j:
                d = pos[i] - pos[j]
                r2 = float(d @ d)
                hij = max(h[i], h[j])
                fac, pot = _short_pair(r2, hij, rs, 0.5 / rs)
                ref[i] -= mass[j] * fac * d
                ref_phi[i] -= mass[j] * pot
                if r2 < hij * hij:
                    soft_u.append(0.5 * math.sqrt(r2) / rs)
    soft_u = np.array(soft_u)
    assert (soft_u < SERIES).sum() > 100 and (soft_u >= SERIES).sum() > 100  # both passes
    scale = np.abs(ref).max()
    assert np.abs(acc - ref).max() < 1e-12 * scale * n
    assert np.abs(phi - ref_phi).max() < 1e-12 * np.abs(ref_phi).max() * n


@pytest.fixture(scope="module")
def clustered_cube():
    """A Plummer core inside a uniform random cube (N = 8000): density contrasts of 1e4."""
    rng = np.random.default_rng(4)
    pos = np.vstack([0.2 * plummer(4000, 5, rmax=10.0), rng.random((4000, 3)) * 2 - 1])
    return pos, np.full(len(pos), 1.0 / len(pos))


def direct_long_range(pos, mass, rs):
    """Direct summation of the long-range kernel (numpy and scipy's erf, independent of the
    solver's closed forms): a = -sum m (erf u - 2u exp(-u^2)/sqrt pi) d / r^3, phi = -sum m
    erf(u) / r, u = r / 2 r_s, self-pairs excluded."""
    acc = np.empty_like(pos)
    phi = np.empty(len(pos))
    for a in range(0, len(pos), 500):
        d = pos[a:a + 500, None, :] - pos[None, :, :]
        r = np.linalg.norm(d, axis=2)
        u = r / (2 * rs)
        with np.errstate(invalid="ignore", divide="ignore"):
            fac = (erf(u) - 2 * u * np.exp(-u * u) / np.sqrt(np.pi)) / r ** 3
            pot = erf(u) / r
        fac[r == 0] = 0.0
        pot[r == 0] = 0.0
        acc[a:a + 500] = -np.einsum("j,ijk->ik", mass, fac[:, :, None] * d)
        phi[a:a + 500] = -(pot * mass).sum(axis=1)
    return acc, phi


@pytest.mark.parametrize("smoothing, bound", [(1.5, 1.5e-3), (2.0, 5e-4)])
def test_mesh_against_direct_long_range(clustered_cube, smoothing, bound):
    """The mesh's long-range force against direct summation of the long-range kernel (64^3
    cells): rms relative error 7e-4 at r_s = 1.5 cells (the default) and 2e-4 at 2 cells,
    falling with r_s / cell as the six-point difference and PCS errors at k r_s ~ 1 do. The
    bounds allow 2x. Potentials (self-potential removed) to 1e-4 of their rms."""
    pos, mass = clustered_cube
    mesh = MeshGravity(64, smoothing=smoothing, workers=2)
    acc, phi = mesh.field(pos, mass)
    ref, ref_phi = direct_long_range(pos, mass, mesh.r_s)
    assert np.sqrt(np.mean(rel_err(acc, ref) ** 2)) < bound
    assert np.sqrt(np.mean((phi - ref_phi) ** 2)) < 1e-4 * np.sqrt(np.mean(ref_phi ** 2))


def test_mesh_field_does_not_depend_on_the_particle_order(clustered_cube):
    """With the particle IDs the mass is assigned in their order, so a permutation of the arrays
    permutes the field, bit for bit (a resumed run, whose particles the SPH sort reordered, gets
    the field of the run it continues); in array order the sums round differently."""
    pos, mass = clustered_cube
    ids = np.arange(pos.shape[0])
    perm = np.random.default_rng(3).permutation(pos.shape[0])
    mesh = MeshGravity(32, workers=2)
    acc, phi = mesh.field(pos, mass, ids=ids)
    acc_p, phi_p = mesh.field(pos[perm], mass[perm], ids=ids[perm])
    assert np.array_equal(acc_p, acc[perm]) and np.array_equal(phi_p, phi[perm])
    assert not np.array_equal(mesh.field(pos[perm], mass[perm])[0], acc[perm])


def treepm_field(pos, mass, eps, G, n_mesh=64, alpha=None, theta=None, a_old=None):
    """TreePM accelerations as the integrator computes them: mesh, then the short-range walk
    with the relative criterion (a_old: a first geometric pass, as in a run's first step)."""
    mesh = MeshGravity(n_mesh, workers=2)
    acc_long, _ = mesh.field(pos, mass, G)
    tree = GravityTree()
    tree.build(pos, mass, eps)
    if theta is not None:
        return tree.field(theta=theta, G=G, split=mesh.r_s)[0] + acc_long
    if a_old is None:
        a_old = tree.field(G=G, split=mesh.r_s)[0] + acc_long
    kw = {} if alpha is None else {"alpha": alpha}
    return tree.field(G=G, a_old=a_old, split=mesh.r_s, **kw)[0] + acc_long


def test_treepm_on_clustered_matter():
    """The two-species Plummer sphere of test_gravity (N = 2e4): rms relative force error below
    1e-3 at the default relative tolerance (measured 6.5e-4; the mesh holds the whole sphere
    within a few r_s, so this is the short-range walk's accuracy)."""
    pos, mass, eps = two_species_plummer()
    ref, _ = direct_summation(pos, mass, eps)
    acc = treepm_field(pos, mass, eps, 1.0)
    assert np.sqrt(np.mean(rel_err(acc, ref) ** 2)) < 1e-3


def sphere(resolution):
    """The zeldovich setup's uniform sphere at z = 60 (dark matter; softening 0.6 of a spacing,
    comoving): the cosmological initial conditions without their perturbations."""
    params, model = resolve({"setup": "zeldovich", "resolution": resolution, "gas": False,
                             "softening_fraction": 0.6})
    st = model.make_state(params)
    return st.pos, st.mass, st.soft / 61


@pytest.fixture(scope="module", params=[16, 32])
def homogeneous(request):
    pos, mass, eps = sphere(request.param)
    ref, _ = direct_summation(pos, mass, eps, G=COSMO.G)
    return pos, mass, eps, ref


def radial_bias(pos, acc, ref):
    """Mean (a - a_direct).r / a_direct.r over the inner half of the sphere: there the force is
    the small residue of cancelling shells, and a bias of it grows with the linear growth
    factor (x47 from z = 60 to 0): 1e-4 keeps the excess expansion below 0.1%."""
    r = np.linalg.norm(pos, axis=1)
    inner = r < 0.5 * r.max()
    return (np.sum((acc - ref) * pos, axis=1) / np.sum(ref * pos, axis=1))[inner].mean()


def test_treepm_removes_the_homogeneous_bias(homogeneous):
    """A tree alone biases the residue: geometric theta 0.7 by -1e-2 (16^3) / -7e-3 (32^3), and
    the relative criterion at its default tolerance by -7e-4 / -4e-4 (the test must see the
    bias, or it would not test). TreePM at the defaults: |bias| < 1e-4 (measured 7e-6 / 1e-6)."""
    pos, mass, eps, ref = homogeneous
    tree = GravityTree()
    tree.build(pos, mass, eps)
    a07 = tree.field(theta=0.7, G=COSMO.G)[0]
    assert radial_bias(pos, a07, ref) < -5e-3
    assert radial_bias(pos, tree.field(G=COSMO.G, a_old=a07)[0], ref) < -2e-4
    assert abs(radial_bias(pos, treepm_field(pos, mass, eps, COSMO.G), ref)) < 1e-4


GRAVITY_KEYS = ("pm_mesh", "opening_criterion", "opening_angle", "opening_alpha", "quadrupole")


def sphere_bias(pos, mass, eps, ref, g):
    """The radial bias of a run's gravity settings g on the homogeneous sphere."""
    if g["pm_mesh"]:
        mesh = MeshGravity(g["pm_mesh"], workers=2)
        acc_long, _ = mesh.field(pos, mass, COSMO.G)
        split = mesh.r_s
    else:
        acc_long, split = 0.0, 0.0
    tree = GravityTree(quadrupole=g["quadrupole"])
    tree.build(pos, mass, eps)
    acc = tree.field(theta=g["opening_angle"], G=COSMO.G, split=split)[0] + acc_long
    if g["opening_criterion"] == "relative":
        acc = tree.field(G=COSMO.G, a_old=acc, alpha=g["opening_alpha"], split=split)[0] \
            + acc_long
    return radial_bias(pos, acc, ref)


@pytest.mark.parametrize("run, gravity", distinct(GRAVITY_KEYS),
                         ids=[names for names, _ in distinct(GRAVITY_KEYS)])
def test_every_cosmological_run_is_unbiased(homogeneous, run, gravity):
    """No scale may run a cosmological simulation with gravity settings whose homogeneous-
    sphere bias exceeds 1e-4 (a scale lowers the resolution, never the accuracy)."""
    pos, mass, eps, ref = homogeneous
    assert abs(sphere_bias(pos, mass, eps, ref, gravity)) < 1e-4, run


def test_the_bias_check_catches_a_biased_setting(homogeneous):
    """The check above fails for the setting the scales used before TreePM."""
    pos, mass, eps, ref = homogeneous
    biased = {"pm_mesh": 0, "opening_criterion": "geometric", "opening_angle": 0.7,
              "opening_alpha": 1e-3, "quadrupole": True}
    assert abs(sphere_bias(pos, mass, eps, ref, biased)) > 1e-3
