"""Tree gravity (solver/gravity.py): the softened kernel against the field of the M4 density, the
tree against direct summation on a clustered two-species distribution, exactness for active
subsets (also of the short-range split), the relative opening criterion, refit after motion,
potential energies of uniform and Plummer spheres, momentum, and the
gravitational timestep. G = 1 throughout."""
import numpy as np
import pytest
from scipy.integrate import quad

from solver.gravity import (ALPHA, SUPPORT, THETA, GravityTree, accelerations, direct_summation,
                            gravity_timestep, potential, potential_energy, spline_pair)
from solver.kernels import kernel_w


def plummer(n, seed, a=1.0, rmax=None):
    rng = np.random.default_rng(seed)
    x = rng.random(n)
    if rmax is not None:
        x *= rmax ** 3 / (rmax ** 2 + a * a) ** 1.5
    r = a * (x ** (-2.0 / 3.0) - 1.0) ** -0.5
    d = rng.normal(size=(n, 3))
    return r[:, None] * d / np.linalg.norm(d, axis=1)[:, None]


def rel_err(acc, ref):
    return np.linalg.norm(acc - ref, axis=1) / np.linalg.norm(ref, axis=1)


# -- the softened kernel ------------------------------------------------------------------------
def m4_field(r, h):
    """(M(<r), phi(r)) of a unit mass spread as the M4 kernel of support h (Monaghan's h/2),
    by numerical integration of the density of solver/kernels.py."""
    rho = lambda s: kernel_w(s, 0.5 * h, 3)  # noqa: E731
    pts = [0.5 * h]
    m_in = quad(lambda s: 4 * np.pi * s * s * rho(s), 0.0, min(r, h),
                points=pts if r > pts[0] else None, epsabs=0, epsrel=1e-13)[0]
    shell = quad(lambda s: 4 * np.pi * s * rho(s), min(r, h), h,
                 points=pts if r < pts[0] else None, epsabs=0, epsrel=1e-13)[0] if r < h else 0.0
    return m_in, -(m_in / r + shell)


def test_spline_kernel_against_m4_density():
    """Inside the support the force is M(<r)/r^2 and the potential -(M(<r)/r + int_r^h 4 pi s rho)
    of the M4 density (quadrature to 1e-13, so 1e-10 is round-off of the closed forms); outside
    it is Newton's to round-off."""
    h = 0.7
    assert quad(lambda s: 4 * np.pi * s * s * kernel_w(s, 0.5 * h, 3), 0, h, points=[0.5 * h])[0] \
        == pytest.approx(1.0, rel=1e-12)
    for r in np.linspace(0.01, 0.999, 37) * h:
        m_in, phi = m4_field(r, h)
        fac, pot = spline_pair(r * r, h)
        assert fac * r ** 3 == pytest.approx(m_in, rel=1e-10, abs=1e-14)
        assert -pot == pytest.approx(phi, rel=1e-10)
    for r in np.array([1.0, 1.0001, 1.5, 3.0, 100.0]) * h:
        fac, pot = spline_pair(r * r, h)
        assert fac == pytest.approx(r ** -3, rel=1e-14)
        assert pot == pytest.approx(1.0 / r, rel=1e-14)
    # Plummer-equivalent softening: phi(0) = -1/eps for the support h = 2.8 eps
    assert spline_pair(0.0, h)[1] == pytest.approx(SUPPORT / h, rel=1e-14)


@pytest.mark.parametrize("eps_test", [0.01, 0.05])
def test_point_mass_through_the_tree(eps_test):
    """One softened point mass (eps 0.02) and massless test particles with a smaller (0.01) or
    larger (0.05) softening: the pair uses h = 2.8 max(eps_i, eps_j), Newton beyond h."""
    rng = np.random.default_rng(3)
    eps_s = 0.02
    h = SUPPORT * max(eps_s, eps_test)
    r = np.concatenate([np.linspace(0.02, 0.99, 30) * h, np.linspace(1.0, 4.0, 10) * h])
    d = rng.normal(size=(r.size, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    pos = np.vstack([[0.0, 0.0, 0.0], r[:, None] * d])
    mass = np.zeros(len(pos))
    mass[0] = 1.0
    eps = np.full(len(pos), eps_test)
    eps[0] = eps_s
    tree = GravityTree()
    tree.build(pos, mass, eps)
    targets = np.arange(1, len(pos))
    acc, phi = tree.field(targets)
    dacc, dphi = direct_summation(pos, mass, eps, targets)
    for k in range(r.size):
        m_in, phi_k = m4_field(r[k], h) if r[k] < h else (1.0, -1.0 / r[k])
        expect = -m_in / r[k] ** 2 * d[k]
        np.testing.assert_allclose(acc[k], expect, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(dacc[k], expect, rtol=1e-9, atol=1e-12)
        assert phi[k] == pytest.approx(phi_k, rel=1e-9)
        assert dphi[k] == pytest.approx(phi_k, rel=1e-9)
    out = r >= h  # exactly Newton's
    np.testing.assert_allclose(acc[out], -d[out] / r[out, None] ** 2, rtol=1e-13)


# -- tree against direct summation --------------------------------------------------------------
def two_species_plummer(n=20000):
    """(pos, mass, eps): a Plummer sphere (a = 1, truncated at 50 a), 20% 'gas' of mass m and
    eps 0.005, 80% 'dark matter' of mass 4 m and eps 0.01 (total mass 1)."""
    rng = np.random.default_rng(11)
    pos = plummer(n, 12, rmax=50.0)
    gas = rng.random(n) < 0.2
    mass = np.where(gas, 1.0, 4.0)
    return pos, mass / mass.sum(), np.where(gas, 0.005, 0.01)


@pytest.fixture(scope="module")
def clustered():
    """The N = 2e4 two-species Plummer sphere and the direct-summation field of every particle."""
    pos, mass, eps = two_species_plummer()
    acc, phi = direct_summation(pos, mass, eps)
    tree = GravityTree()
    tree.build(pos, mass, eps)
    return pos, mass, eps, acc, phi, tree


def test_tree_against_direct_summation(clustered):
    """rms relative force error below 0.5% at the default opening angle (quadrupoles), a level
    well below the discreteness noise of an N-body force; the error falls monotonically with
    theta for monopoles and quadrupoles; potentials to 1e-3."""
    pos, mass, eps, ref, ref_phi, tree = clustered
    acc, phi = tree.field(theta=THETA)
    rms = np.sqrt(np.mean(rel_err(acc, ref) ** 2))
    assert rms < 5e-3
    assert np.sqrt(np.mean((phi / ref_phi - 1.0) ** 2)) < 1e-3
    errors = {}
    for quadrupole in (False, True):
        errors[quadrupole] = np.array([
            np.sqrt(np.mean(rel_err(tree.field(theta=theta, quadrupole=quadrupole)[0], ref) ** 2))
            for theta in (0.9, 0.7, 0.5, 0.3)])
        assert np.all(np.diff(errors[quadrupole]) < 0), errors
    assert np.all(errors[True] < errors[False]), errors  # quadrupoles help at every theta
    # the public wrappers are the same computation
    np.testing.assert_array_equal(accelerations(tree), tree.field()[0])
    np.testing.assert_array_equal(potential(tree), tree.field()[1])


def test_active_subset_is_exact(clustered):
    """A random 10% subset gets bit-for-bit the forces of the full computation (each target
    receives the interactions of its own walk, in the same order, whatever its group)."""
    pos, mass, eps, ref, ref_phi, tree = clustered
    subset = np.random.default_rng(5).choice(len(pos), len(pos) // 10, replace=False)
    for quadrupole in (False, True):
        acc, phi = tree.field(theta=THETA, quadrupole=quadrupole)
        acc_s, phi_s = tree.field(subset, theta=THETA, quadrupole=quadrupole)
        np.testing.assert_array_equal(acc_s, acc[subset])
        np.testing.assert_array_equal(phi_s, phi[subset])
    single = GravityTree(group_size=1)  # one walk per target: the same numbers again
    single.build(pos, mass, eps)
    np.testing.assert_array_equal(single.field(subset)[0], acc_s)
    for kw in ({"split": 0.5}, {"split": 0.5, "a_old": acc}):  # TreePM's short-range walk
        acc, phi = tree.field(**kw)
        kw_s = {**kw, "a_old": kw["a_old"][subset]} if "a_old" in kw else kw
        acc_s, phi_s = tree.field(subset, **kw_s)
        np.testing.assert_array_equal(acc_s, acc[subset])
        np.testing.assert_array_equal(phi_s, phi[subset])


def test_relative_criterion_clustered(clustered):
    """The relative criterion G M l^3 / r^5 <= alpha |a_old| (a_old from a first geometric pass,
    as in a run's first step): rms error below 1e-3 at the default alpha (measured 6.5e-4) and
    falling monotonically with alpha; per-target criteria keep an active subset bit for bit
    equal to the full evaluation (a target's walk depends only on its own a_old). The
    homogeneous matter it cannot make unbiased alone is test_treepm.py's."""
    pos, mass, eps, ref, ref_phi, tree = clustered
    a_old = tree.field(theta=THETA)[0]
    alphas = (0.03, 0.01, 0.003, ALPHA, 3e-4)
    errors = np.array([np.sqrt(np.mean(rel_err(tree.field(a_old=a_old, alpha=alpha)[0], ref) ** 2))
                       for alpha in alphas])
    assert errors[alphas.index(ALPHA)] < 1e-3
    assert np.all(np.diff(errors) < 0), errors
    acc, phi = tree.field(a_old=a_old)
    subset = np.random.default_rng(6).choice(len(pos), len(pos) // 10, replace=False)
    acc_s, phi_s = tree.field(subset, a_old=a_old[subset])
    np.testing.assert_array_equal(acc_s, acc[subset])
    np.testing.assert_array_equal(phi_s, phi[subset])
    np.testing.assert_array_equal(tree.field(a_old=np.linalg.norm(a_old, axis=1))[0], acc)


def test_momentum(clustered):
    """Direct summation is pairwise antisymmetric (softening max(eps_i, eps_j)): sum m a vanishes
    to round-off. Tree forces are not; their net force is bounded by the force errors: if the
    per-particle errors (rms eps_f ~ 2e-3 here) were independent it would be ~eps_f/sqrt(N) =
    1.5e-5 of sum m|a|; 1e-4 allows for their correlation while catching a systematic bias."""
    pos, mass, eps, ref, ref_phi, tree = clustered
    scale = np.sum(mass * np.linalg.norm(ref, axis=1))
    assert np.abs((mass[:, None] * ref).sum(axis=0)).max() < 1e-12 * scale
    acc, _ = tree.field()
    assert np.abs((mass[:, None] * acc).sum(axis=0)).max() < 1e-4 * scale


def test_refit_after_motion(clustered):
    """After the particles move (a rotation plus a shear of 10% of the radius), a refit (same
    topology, fresh boxes and moments) keeps the accuracy against direct summation; a refit at
    unchanged positions reproduces the built tree exactly."""
    pos, mass, eps, ref, ref_phi, tree = clustered
    tree2 = GravityTree()
    tree2.build(pos, mass, eps)
    acc0, _ = tree2.field()
    c, s = np.cos(0.8), np.sin(0.8)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    moved = pos @ rot.T
    moved[:, 0] += 0.1 * moved[:, 1]
    tree2.refit(moved)
    sample = np.random.default_rng(2).choice(len(pos), 2000, replace=False)
    acc, _ = tree2.field(sample)
    dacc, _ = direct_summation(moved, mass, eps, sample)
    assert np.sqrt(np.mean(rel_err(acc, dacc) ** 2)) < 5e-3
    tree2.refit(pos)
    np.testing.assert_array_equal(tree2.field()[0], acc0)


# -- potential energy ---------------------------------------------------------------------------
def softening_shift(h):
    """int_0^h 4 pi r^2 (1/r - pot(r)) dr: the softened pair potential's deficit integrated over
    a uniform unit density (the relative change of W for smooth densities is this times
    int rho^2 dV / (2 |W|))."""
    return quad(lambda r: 4 * np.pi * (r - r * r * spline_pair(r * r, h)[1]), 0, h,
                points=[0.5 * h])[0]


@pytest.mark.parametrize("model", ["uniform", "plummer"])
def test_potential_energy(model):
    """W = 1/2 sum m phi against -3GM^2/(5R) (uniform sphere) and -3 pi G M^2/(32 a) (Plummer),
    N = 5e4 equal masses, eps = 0.01. The expectation for N sampled particles is the analytic
    value times (N-1)/N (no self-pairs), plus the softening's shift (computed: 7e-5 and 3e-5 of
    W). W is a U-statistic of the pair kernel 1/r: its sampling noise, 2 std(psi)/(mean(psi)
    sqrt N) with psi the analytic potential at the particles, is 1e-3 (uniform) and 3.5e-3
    (Plummer), and W must lie within four of those. Subtracting the linear (Hajek) projection of
    that noise, m^2 (N-1) sum_i (psi_i - mean psi), leaves the O(1/N) remainder (2e-5 scatter
    over seeds) and the tree's potential error (2e-5 at theta 0.7): that must agree to 2e-4."""
    n = 50000
    rng = np.random.default_rng(21)
    if model == "uniform":
        r = rng.random(n) ** (1 / 3)
        d = rng.normal(size=(n, 3))
        pos = r[:, None] * d / np.linalg.norm(d, axis=1)[:, None]
        psi = (3.0 - r * r) / 2.0  # -phi of the unit sphere, M = R = 1
        psi_mean = 6.0 / 5.0
        w_exact = -3.0 / 5.0
        rho2 = 3.0 / (4 * np.pi)  # int rho^2 dV
    else:
        pos = plummer(n, 22)
        r = np.linalg.norm(pos, axis=1)
        psi = 1.0 / np.sqrt(1.0 + r * r)
        psi_mean = 3.0 * np.pi / 16.0
        w_exact = -3.0 * np.pi / 32.0
        rho2 = quad(lambda s: 4 * np.pi * s * s * (3 / (4 * np.pi) * (1 + s * s) ** -2.5) ** 2,
                    0, np.inf)[0]
    mass = np.full(n, 1.0 / n)
    eps = np.full(n, 0.01)
    tree = GravityTree()
    tree.build(pos, mass, eps)
    w = potential_energy(mass, potential(tree))
    shift = softening_shift(SUPPORT * 0.01) * rho2 / 2.0
    assert abs(shift / w_exact) < 1e-4
    expect = w_exact * (n - 1) / n + shift
    sigma = 2.0 * psi.std() / (psi.mean() * np.sqrt(n))
    assert abs(w / expect - 1.0) < 4.0 * sigma, (w, expect, sigma)
    w_projected = w + mass[0] ** 2 * (n - 1) * np.sum(psi - psi_mean)
    assert abs(w_projected / expect - 1.0) < 2e-4, (w_projected, expect)


# -- timestep -----------------------------------------------------------------------------------
def test_gravity_timestep():
    acc = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]])
    eps = np.array([0.02, 0.02])
    dt = gravity_timestep(acc, eps)
    assert dt[0] == pytest.approx(np.sqrt(2 * 0.025 * 0.02 / 5.0), rel=1e-14)
    assert np.isinf(dt[1])
    assert gravity_timestep(acc, eps, eta=0.1)[0] == pytest.approx(2.0 * dt[0], rel=1e-14)
