"""Sod shock tube against the exact Riemann solution, in 1D and as a 3D tube on a lattice."""
import numpy as np
import pytest

from solver.analytic.riemann import exact_riemann
from solver.integrate import RunError
from solver.params import ParamError
from solver.setups import resolve
from tests.conftest import energy_drift

SOD = dict(left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4)


def l1_errors(snap, region=0.4):
    """Mean |SPH - exact| of rho, vx, P over |x| < region (the waves stay inside |x| < 0.36)."""
    x = snap["Coordinates"][:, 0]
    s = (np.abs(x) < region) & (snap["Boundary"] == 0)
    ex = exact_riemann(x[s], snap["Time"], **SOD)
    return np.array([np.mean(np.abs(snap["Density"][s] - ex["rho"])),
                     np.mean(np.abs(snap["Velocities"][s, 0] - ex["vx"])),
                     np.mean(np.abs(snap["Pressure"][s] - ex["P"]))])


def test_sod_1d_converges(simulate):
    """L1 errors fall at close to first order (shocks and the contact are smeared over a few h,
    so L1 ~ h): measured 0.022, 0.013, 0.0069 in rho at 100, 200, 400 particles per unit length
    (the SPH literature's first-order L1 convergence for Sod). Energy: the boundary particles
    are frozen, so the sum is conserved to the time-integration error, measured 1e-4."""
    errors = []
    for res in (100, 200, 400):
        snap, diag = simulate(name=f"sod{res}", setup="sod", resolution=res, n_diagnostics=4)
        errors.append(l1_errors(snap))
        assert energy_drift(diag) < 5e-4
    errors = np.array(errors)
    order = np.log2(errors[:-1] / errors[1:])
    assert (order > 0.6).all(), f"L1 errors {errors} do not converge"
    assert errors[-1, 0] < 0.01


def test_sod_3d_tube(simulate):
    """The 3D tube (cubic lattice, periodic 12x12 cross-section on the dense side) matches the 1D
    result at the same h: at 32 particles per unit length (h = 0.0375), L1(rho) = 0.034, about the
    1D value at h = 0.0375/1.4 scaled by the first-order convergence. Bound 0.045. The two
    lattices (12x12 and 6x6 across) do not match at the contact, which stirs transverse motion
    there: rms measured 0.05% of the post-shock speed; bound 1%. Each lattice plane is uniform
    across the tube, so the width cannot change the result once the minimum image is right:
    16 across gives the same L1 to 1e-8 (an 8-wide tube, whose neighbour radius exceeded half
    its width, gave L1(rho) = 0.032 and 0.13% transverse motion)."""
    snap, diag = simulate(setup="sod", dimension=3, resolution=32, tube_width=12, n_diagnostics=4)
    err = l1_errors(snap)
    assert err[0] < 0.045 and err[2] < 0.06
    assert np.sqrt(np.mean(snap["Velocities"][:, 1:] ** 2)) < 0.01 * 0.927
    assert energy_drift(diag) < 1e-3
    wide, _ = simulate(name="wide", setup="sod", dimension=3, resolution=32, tube_width=16,
                       n_diagnostics=4)
    assert np.allclose(l1_errors(wide), err, rtol=1e-6, atol=0)


def test_tube_narrower_than_the_neighbour_radius_is_refused():
    """With hfact 1.2 and Sod's density ratio 8, 2 h LIST_PAD on the sparse side is 5.28 dense
    spacings, so a width of 10 spacings would let the minimum image miss a neighbour's second
    periodic copy; 11 is the narrowest allowed."""
    p, setup = resolve({"setup": "sod", "dimension": 3, "resolution": 32, "tube_width": 10})
    with pytest.raises(ParamError, match=r"'tube_width' = 10 is not allowed.*> 10\.56"):
        setup.make_state(p)
    p["tube_width"] = 11
    setup.make_state(p)


def test_run_stops_when_the_neighbour_radius_reaches_half_a_periodic_box(simulate):
    """A 2D Orszag-Tang run 4 particles across has 2 h LIST_PAD = 0.66 of its unit box."""
    with pytest.raises(RunError, match="reaches half the periodic box"):
        simulate(setup="orszag_tang", resolution=4, t_end=0.01, output_times=[0.01])
