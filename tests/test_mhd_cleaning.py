"""Divergence cleaning on an initial div B blob (setup ``divb_blob``: Dedner et al. 2002;
Tricco & Price 2012, sec. 5.1): 2D periodic [-0.5, 1.5]^2, rho = 1, P = 6, v = (1, 1),
B = (b(r), 0, 1/sqrt(4 pi)), 50 particles per row (2900), to t = 0.3, sampled every 0.025.

The hyperbolic/parabolic system dB/dt = -grad psi, dpsi/dt = -v_M^2 div B - sigma v_M psi/h is,
per eigenmode of the discrete operators (the conjugate pair of notes sec. 6), a damped wave
    psi'' + psi'/tau + v_M^2 kappa^2 psi = 0,   1/tau = sigma v_M/h,
underdamped (waves carrying div B away at v_M, damped at 1/(2 tau)) for sigma < 2 kappa h and
overdamped (diffusion of div B with coefficient v_M^2 tau = v_M h/sigma) above. For the blob
(kappa ~ pi/r0 ~ 9, h = 0.045) the crossover is at sigma ~ 0.8, so cleaning is most effective
near sigma ~ 0.3 and weaker both below (less damping) and above (slower diffusion): Tricco &
Price's optimum sigma = 0.2-0.3 in 2D. Energy: the hyperbolic part conserves energy exactly and
the damping removes Q = sum_i m_i psi_i^2 sigma/(rho_i v_M,i h_i) per unit time, all of it from
the magnetic + psi energy (Tricco & Price 2012: cleaning only removes magnetic energy).
"""
import numpy as np
import pytest
from scipy.integrate import simpson

from solver.integrate import Simulation
from solver.setups import resolve

T_END, DT = 0.3, 0.025
SIGMAS = [0.1, 0.3, 1.0, 3.0]
STRONG = 5.0  # the sweep's largest sigma: its damping needs the step limit C_PSI (timestep.py)


pytestmark = pytest.mark.usefixtures("serial")  # tests/conftest.py


def blob_series(scheme, sigma=1.0):
    """Rows (t, E_div, mean h|div B|/|B|, E_total, E_mag + E_psi, Q) at every sample time;
    E_div = sum m/rho (h div B)^2, the div B energy in units of B^2 times area."""
    p, setup = resolve({"setup": "divb_blob", "scheme": scheme, "sigma": sigma,
                        "resolution": 50, "t_end": T_END})
    st = setup.make_state(p)
    sim = Simulation(st, p)
    sim.initialise()  # density and div B at t = 0
    rows = []
    for i in range(int(round(T_END / DT)) + 1):
        if i:
            sim.advance_to(i * DT)
        e = st.energies()
        e.pop("momentum")
        q = np.sum(st.mass * st.psi ** 2 * sigma / (st.rho * st.fast_speed() * st.h)) \
            if sim.cleaning else 0.0
        err = np.mean(st.h * np.abs(st.divB) / np.linalg.norm(st.B, axis=1))
        rows.append((st.time, np.sum(st.mass / st.rho * (st.h * st.divB) ** 2), err,
                     sum(e.values()), e["magnetic_energy"] + e["psi_energy"], q))
    return np.array(rows)


@pytest.fixture(scope="module")
def runs():
    out = {"control": blob_series("control")}
    for s in SIGMAS + [STRONG]:
        out[s] = blob_series("cleaned", s)
    return out


def e_div_at(r, t):
    """E_div at the sample nearest t."""
    return r[np.argmin(np.abs(r[:, 0] - t)), 1]


def dissipated(r):
    """Simpson integral of the damping rate Q over the samples (12 intervals)."""
    return simpson(r[:, 5], x=r[:, 0])


def test_without_cleaning_the_blob_is_only_advected(runs):
    """The flow is uniform, so the particles move rigidly and the field is carried unchanged:
    E_div stays at its initial value (measured change 2e-4 over t = 0.3, from the small
    div B forces (Borve term) that perturb the lattice); bound 1%."""
    ed = runs["control"][:, 1]
    assert np.abs(ed / ed[0] - 1.0).max() < 0.01


def test_cleaning_removes_the_divergence(runs):
    """E_div at t = 0.3 relative to the uncleaned run: measured 0.070 (sigma = 0.1), 0.0032
    (0.3), 0.042 (1), 0.17 (3). Every sigma must remove at least a factor 5 (the weakest, sigma
    = 3, removes 6); near the optimum (0.3) at least a factor 100 (measured 310). The mean
    h|div B|/|B| falls with it (measured 0.0117 -> 0.0026 at sigma = 0.3; bound: below half of
    the uncleaned value, which stays at 0.0117)."""
    ctrl = runs["control"][-1]
    for s in SIGMAS:
        assert runs[s][-1, 1] < ctrl[1] / 5.0, s
    assert runs[0.3][-1, 1] < ctrl[1] / 100.0
    assert runs[0.3][-1, 2] < 0.5 * ctrl[2]


def test_sigma_dependence_hyperbolic_and_parabolic_ranges(runs):
    """Underdamped range: more damping, faster cleaning, E_div(sigma = 0.3) < E_div(0.1).
    Overdamped (parabolic) range: the div B diffuses with coefficient v_M h/sigma, so larger
    sigma cleans *slower*, E_div(3) > E_div(1) > E_div(0.3), and the solution depends on t/sigma
    only: E_div(sigma = 3, t = 0.3) = E_div(sigma = 1, t = 0.1), measured ratio 0.944. The
    telegraph equation's departure from pure diffusion is O((kappa h/sigma)^2) ~ 0.16 at
    sigma = 1 for the blob's scale, hence the bound |ratio - 1| < 0.2."""
    final = {s: runs[s][-1, 1] for s in SIGMAS}
    assert final[0.3] < final[0.1]
    assert final[3.0] > final[1.0] > final[0.3]
    assert abs(final[3.0] / e_div_at(runs[1.0], 0.1) - 1.0) < 0.2


@pytest.mark.parametrize("sigma", [0.1, 0.3, 1.0])
def test_cleaning_only_dissipates_magnetic_energy(runs, sigma):
    """The total energy (kinetic + thermal + magnetic + psi) falls at every sample (cleaning
    never adds energy), and what it loses is the integrated damping rate Q: measured
    (Delta E + int Q dt) / int Q dt = +0.25%, +0.9%, +1.0% at sigma = 0.1, 0.3, 1. The
    mismatch is the quadrature of Q from 13 samples, the explicit integration of the damping
    term (dt/tau = min(C_cour sigma, C_PSI) v_M/v_sig per step, 0.3 sigma up to sigma = 1.67;
    at sigma = 3 the mismatch grows to 3.3%, which is why sigma = 3 is not checked here) and
    the energy drift of the uncleaned run (Borve term: 1.3-1.6% of int Q); bound 3%. The loss
    comes out of E_mag + E_psi (measured -0.7%, -0.03%, -0.4% of int Q, while the uncleaned
    run's E_mag itself drifts by 3% of it through the div B force on the flow; bound 3%):
    cleaning does not take energy from the flow."""
    r = runs[sigma]
    total, magpsi = r[:, 3], r[:, 4]
    assert (np.diff(total) < 0.0).all()
    q = dissipated(r)
    assert abs((total[-1] - total[0]) + q) < 0.03 * q
    assert abs((magpsi[-1] - magpsi[0]) + q) < 0.03 * q


def test_strong_damping_is_stable(runs):
    """sigma = 5: the damping rate sigma v_M/h times the Courant step would be 1.5 per step,
    beyond the kick-drift-kick's stability bound of 1 (solver/timestep.py), where the blob's
    total energy grew by 22% and E_div by 2000x over t = 0.3 (measured without the limit).
    With dt <= C_PSI h/(sigma v_sig), the total energy falls at every sample, and the
    overdamped solution depends on t/sigma only, as at sigma = 3 above: E_div(sigma = 5,
    t = 0.25) = E_div(sigma = 1, t = 0.05), measured ratio 0.878; bound |ratio - 1| < 0.2, as
    there (the telegraph equation's departure from diffusion, ~0.16 at sigma = 1)."""
    r, r1 = runs[STRONG], runs[1.0]
    assert (np.diff(r[:, 3]) < 0.0).all()
    assert abs(e_div_at(r, 0.25) / e_div_at(r1, 0.05) - 1.0) < 0.2


def test_the_signal_cleaning_speed_is_the_largest_pair_signal_speed():
    """cleaning_speed 'signal' (GCD+'s choice, solver/mhd.py) puts v_M = max_j v_sig,ij (the
    Courant's) into dpsi/dt = -v_M^2 div B - sigma v_M psi/h - psi div v/2, and 'fast' the local
    sqrt(c^2 + v_A^2); in a converging flow the first exceeds the second. Both are checked
    against the equation from the arrays of one force evaluation, to round-off."""
    out = {}
    for speed in ("fast", "signal"):
        p, setup = resolve({"setup": "divb_blob", "scheme": "cleaned", "sigma": 0.3,
                            "resolution": 24, "cleaning_speed": speed})
        st = setup.make_state(p)
        st.vel[:, :2] = -(st.pos[:, :2] - 0.5)  # converging: approaching pairs, v_sig > v_M
        st.psi[:] = np.random.default_rng(1).normal(0.0, 0.1, st.n)
        sim = Simulation(st, p)
        sim.initialise()
        out[speed] = (st.dpsidt.copy(), st.vsig.copy(), st.fast_speed(), st.divB.copy(),
                      st.divv.copy(), st.psi.copy(), st.h.copy())
    for speed, (dpsi, vsig, vfast, divb, divv, psi, h) in out.items():
        vm = vsig if speed == "signal" else vfast
        expect = -vm ** 2 * divb - 0.3 * vm * psi / h - 0.5 * psi * divv
        np.testing.assert_allclose(dpsi, expect, rtol=1e-10, atol=1e-12 * np.abs(expect).max())
    vsig, vfast = out["signal"][1], out["signal"][2]
    assert np.all(vsig >= vfast * (1 - 1e-12)) and np.median(vsig / vfast) > 1.05
