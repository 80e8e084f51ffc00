"""SPMHD operators on fields whose exact answer is known pointwise: a uniform field on periodic
lattices (2D hexagonal, 3D cubic) and on an irregular particle set, checked array by array
through Simulation.forces (one density + force evaluation, every particle active)."""
import numpy as np
import pytest

from solver.analysis.cluster import artificial_eta
from solver.integrate import Simulation
from solver.params import validate
from solver.setups.lattice import cubic, hexagonal
from solver.state import Box, State

B_UNIFORM = np.array([0.3, -0.2, 0.5])
MHD_SCHEMES = ["standard", "control", "constant", "cleaned", "pm05_cleaned", "tp13_cleaned"]


def make_state(pos, ndim, B, vel=(0.0, 0.0, 0.0), u=1.0):
    """Unit-mass particles in the periodic unit box with a uniform field and flow."""
    box = Box.make(ndim, [0.0] * 3, [1.0] * 3, periodic=True)
    st = State.allocate(len(pos), box, 5.0 / 3.0)
    st.pos[:] = pos
    st.mass[:] = 1.0 / len(pos)
    st.rho[:] = 1.0
    st.omega[:] = 1.0
    st.h[:] = 1.2 * st.mass ** (1.0 / ndim)
    st.u[:] = u
    st.vel[:] = vel
    st.B[:] = B
    st.alpha[:] = 0.5
    st.alpha_B[:] = 0.3  # PM05 must decay it, TP13 must reset it; "constant" overwrites it
    return st


def evaluate(st, scheme, ndim, **extra):
    """Density and forces of every particle at t = 0, as the first step of a run computes them."""
    p = validate({"setup": "operators", "scheme": scheme, "dimension": ndim, **extra}, {}, {})
    sim = Simulation(st, p)
    sim.dt_tick = 1e-3  # the PM05 switch integrates over the step that ends now: make it one
    st.ti_begin[:] = -1  # tick long (any positive length)
    st.ti_step[:] = 1
    st.vel_pred[:] = st.vel
    st.u_pred[:] = st.u
    st.B_pred[:] = st.B
    st.psi_pred[:] = st.psi
    sim.forces(0)
    return st


def force_scale(st):
    """(P + B^2/2)/(rho h): the size of one neighbour's term in the momentum sum."""
    b2 = np.sum(st.B ** 2, axis=1)
    return np.max((st.pressure() + 0.5 * b2) / (st.rho * st.h))


LATTICES = {
    "2d-hexagonal": (2, lambda: hexagonal(32, [0.0, 0.0], [1.0, 1.0])),
    "3d-cubic": (3, lambda: cubic([12, 12, 12], [0.0] * 3, [1.0] * 3)),
}


@pytest.mark.parametrize("lattice", list(LATTICES))
@pytest.mark.parametrize("scheme", MHD_SCHEMES)
def test_uniform_field_on_lattice(lattice, scheme):
    """Uniform oblique B, uniform pressure and a uniform flow on a periodic lattice: every
    B_ij and v_ij vanishes, so div B, curl B, |grad B|, dB/dt (induction, resistivity, cleaning)
    and dpsi/dt are exactly zero; the force vanishes by the lattice's inversion symmetry, so it
    is round-off: each of the ~20-60 neighbour terms is of size force_scale (P + B^2/2)/(rho h)
    and they cancel pairwise to ~1e-15 of it (measured 6e-15 in 2D, 3e-15 in 3D), bound 1e-12.
    No resistive heating (|B_ij| = 0). The switches see no gradient: TP13 sets alpha_B = 0 and
    PM05 decays it from 0.3; the divergence error log10(h|div B|/|B|) is at its floor, -inf."""
    ndim, make = LATTICES[lattice]
    st = evaluate(make_state(make(), ndim, B_UNIFORM, vel=(0.7, -0.4, 0.2)), scheme, ndim)
    assert np.abs(st.acc).max() < 1e-12 * force_scale(st)
    assert np.all(st.divB == 0.0)
    assert np.all(st.dBdt == 0.0)
    assert np.all(st.dpsidt == 0.0)
    assert np.abs(st.dudt).max() < 1e-12 * force_scale(st) * np.abs(st.vel).max()
    assert np.all(np.isneginf(st.divb_error()))
    if scheme == "tp13_cleaned":
        assert np.all(st.alpha_B == 0.0)
    elif scheme in ("standard", "pm05_cleaned"):
        assert np.all(st.alpha_B < 0.3)  # decaying towards 0 (no source)


@pytest.mark.parametrize("decay", ["sound", "fast"])
def test_pm05_decays_on_the_chosen_speed(decay):
    """With no source (a uniform field) PM05's alpha_B decays over the step as
    alpha_B = 0.3 exp(-0.2 v dt/h), v the sound speed c (pm05_decay: sound, the default) or the
    fast speed sqrt(c^2 + B^2/rho) (fast); here v_M/c = 1.16 and the two differ by 9e-4, nine
    orders above the bound of 1e-12 (the closed form is evaluated in another order)."""
    ndim, make = LATTICES["2d-hexagonal"]
    st = evaluate(make_state(make(), ndim, B_UNIFORM), "pm05_cleaned", ndim, pm05_decay=decay)
    c2 = st.gamma * (st.gamma - 1.0) * st.u
    v = np.sqrt(c2 + (np.sum(st.B ** 2, axis=1) / st.rho if decay == "fast" else 0.0))
    assert np.allclose(st.alpha_B, 0.3 * np.exp(-0.2 * v * 1e-3 / st.h), rtol=1e-12, atol=0)


def test_applied_resistivity_is_the_eta_of_the_artificial_term():
    """A weak field B_y = 1e-4 sin(2 pi x) at rest on the 2D hexagonal lattice with alpha_B =
    0.5 ('constant' without eta: the artificial term): its dB/dt equals the physical-eta term's
    with eta = the applied resistivity of the Figs 7 and 10 profiles (analysis.cluster's
    artificial_eta, mhd.applied_resistivity). The per-pair eta matches each pair exactly, and
    each neighbour shell of the lattice is six-fold symmetric, so the weighting is exact for the
    Laplacian; the sine's fourth-order term is what is left: measured 5e-6 of dB/dt at 32 per
    row (2e-4 at 64, 8e-5 at 128), bound 1e-3, below (k h)^2/12 = 4e-3. The applied eta is
    1.12 x alpha_B c h/2, the isotropic estimate the profiles used before."""
    pos = hexagonal(32, [0.0, 0.0], [1.0, 1.0])

    def sine(st):
        st.B[:] = 0.0
        st.B[:, 1] = 1e-4 * np.sin(2.0 * np.pi * st.pos[:, 0])
        return st
    art = evaluate(sine(make_state(pos, 2, B_UNIFORM)), "constant", 2)
    p = validate({"setup": "operators", "scheme": "constant", "dimension": 2}, {}, {})
    eta = artificial_eta(art, p)
    assert np.ptp(eta) < 1e-6 * eta.mean()  # one eta: every particle sees the same pairs
    phys = evaluate(sine(make_state(pos, 2, B_UNIFORM)), "constant", 2, eta=float(eta.mean()))
    a, b = art.dBdt[:, 1], phys.dBdt[:, 1]
    assert np.abs(a - b).max() < 1e-3 * np.abs(a).max()
    c = np.sqrt(art.gamma * (art.gamma - 1.0) * art.u)
    assert 1.0 < eta.mean() / np.mean(0.5 * art.alpha_B * c * art.h) < 1.3
    # each particle its own eta (the tree order undone): alpha_B = 0.5 + 0.4 sin(2 pi y) makes
    # eta_i follow alpha_B,i, up to alpha's mean over the neighbours (its curvature over 2h:
    # measured 3.7%; a scrambled order gives 8x)
    art.alpha_B[:] = 0.5 + 0.4 * np.sin(2.0 * np.pi * art.pos[:, 1])
    varying = artificial_eta(art, p)
    assert np.abs(varying / (eta.mean() * art.alpha_B / 0.5) - 1.0).max() < 0.1


def jittered_lattice(ndim, n, amount, seed=1):
    rng = np.random.default_rng(seed)
    pos = hexagonal(n, [0.0, 0.0], [1.0, 1.0]) if ndim == 2 else cubic([n] * 3, [0.0] * 3,
                                                                         [1.0] * 3)
    pos[:, :ndim] += amount / n * (rng.random((len(pos), ndim)) - 0.5)
    return pos % 1.0


@pytest.mark.parametrize("ndim,n", [(2, 32), (3, 12)])
def test_borve_term_leaves_isotropic_magnetic_pressure(ndim, n):
    """On an irregular particle set (a lattice jittered by +-25% of the spacing) a uniform field
    gives a non-zero SPH force: the stress tensor S = -B^2/2 I + BB summed with the kernel
    gradients leaves a discretisation error. With S_i = S_j = S the anisotropic part is
    B (B . X), X = sum_j m_j rhat (G_i + G_j)/rho^2, and the Borve term removes exactly
    B (div B)^S/rho = B (B . X) (the same symmetric operator, the paper's beta_hat = 1). What is
    left must equal the error of an isotropic pressure B^2/2, i.e. the hydro force with
    P' = P + B^2/2: agreement to round-off (measured 1e-15 of force_scale, bound 1e-12).
    The jitter makes that error large (measured 1.0 and 0.8 of force_scale in 2D and 3D); with
    beta_hat = 0 the anisotropic part stays (measured 0.20 and 0.24 of force_scale; bound: more
    than 1e-4), so the comparison can fail. Uniform flow: v_ij = 0, so dB/dt = 0 exactly."""
    pos = jittered_lattice(ndim, n, 0.5)
    mhd = evaluate(make_state(pos, ndim, B_UNIFORM, vel=(0.3, 0.1, 0.0)), "control", ndim)
    scale = force_scale(mhd)
    assert np.all(mhd.dBdt == 0.0) and np.all(mhd.divB == 0.0)
    order = np.argsort(mhd.ids)  # the tree sort reorders particles
    b2 = np.sum(B_UNIFORM ** 2)
    hyd = make_state(pos, ndim, 0.0, vel=(0.3, 0.1, 0.0))
    rho = mhd.rho[order]
    hyd.u[:] = 1.0 + 0.5 * b2 / ((hyd.gamma - 1.0) * rho)
    hyd = evaluate(hyd, "hydro", ndim)
    h_order = np.argsort(hyd.ids)
    assert np.allclose(hyd.rho[h_order], rho, rtol=1e-12)
    diff = mhd.acc[order] - hyd.acc[h_order]
    assert np.abs(hyd.acc).max() > 1e-3 * scale  # the set is irregular enough to matter
    assert np.abs(diff).max() < 1e-12 * scale
    raw = evaluate(make_state(pos, ndim, B_UNIFORM), "control", ndim, beta_borve=0.0)
    assert np.abs(raw.acc[np.argsort(raw.ids)] - mhd.acc[order]).max() > 1e-4 * scale
