"""The background cosmology and the cosmological code units (solver/cosmology.py, units.py)."""
import numpy as np
import pytest
from astropy import units as u
from scipy.integrate import quad, solve_ivp

from solver.cosmology import Cosmology
from solver.units import COSMO

cosmo = Cosmology()


def test_code_units():
    # G = 4.3009e-6 kpc (km/s)^2 / Msun (CODATA/IAU via astropy) -> 43009 per 1e10 Msun
    assert COSMO.G == pytest.approx(4.30092e4, rel=1e-5)
    assert COSMO.time.to_value(u.Gyr) == pytest.approx(0.977792, rel=1e-5)
    # magnetic pressure: B_code^2/2 in code pressure units equals B_gauss^2 / (8 pi) in cgs
    b_code = 2.5
    b_gauss = b_code * COSMO.magnetic_field_gauss
    assert b_gauss ** 2 / (8 * np.pi) == pytest.approx(0.5 * b_code ** 2 * COSMO.pressure_cgs,
                                                       rel=1e-12)
    assert COSMO.to_code(1e-11 * u.G) == pytest.approx(1e-11 / COSMO.magnetic_field_gauss)
    assert COSMO.to_code(1 * u.Mpc) == pytest.approx(1000.0)
    assert COSMO.to_code(6.4e27 * u.cm ** 2 / u.s) == pytest.approx(
        6.4e27 / (3.0856775814913673e21 * 1e5), rel=1e-9)


def test_redshift_time_round_trip():
    for z in (60.0, 3.0, 0.5, 0.0):
        assert cosmo.redshift(cosmo.time(z)) == pytest.approx(z, rel=1e-6, abs=1e-8)
    assert cosmo.time(0.0) * COSMO.time.to_value(u.Gyr) == pytest.approx(
        cosmo.astropy.age(0).to_value(u.Gyr), rel=1e-12)


def test_homogeneous_sphere_follows_a_of_t():
    """The isolated sphere's equation of motion, r'' = -G M(<r)/r^2 + Omega_L H0^2 r, with the
    Hubble flow at z = 60, reproduces astropy's a(t): checks G, H0, rho_crit and the Lambda term
    in code units together (the ODE is solved to 1e-10, so the residual is the units' error)."""
    z0 = 60.0
    r0 = 1000.0  # kpc, physical
    mass = 4.0 / 3.0 * np.pi * r0 ** 3 * cosmo.omega_m * cosmo.rho_crit(0.0) * (1 + z0) ** 3
    t0, t1 = cosmo.time(z0), cosmo.time(0.0)

    def rhs(t, y):
        return [y[1], -COSMO.G * mass / y[0] ** 2 + cosmo.lambda_term * y[0]]

    zs = np.array([30.0, 10.0, 3.0, 1.0, 0.0])
    sol = solve_ivp(rhs, (t0, t1), [r0, cosmo.hubble(z0) * r0], t_eval=[cosmo.time(z) for z in zs],
                    rtol=1e-11, atol=1e-9)
    expected = r0 * (1 + z0) / (1 + zs)
    np.testing.assert_allclose(sol.y[0], expected, rtol=1e-6)


def test_background_terms_of_the_peculiar_motion():
    """The comoving drift factor int dt/a^2 against scipy's adaptive quadrature in a (dt =
    da / (a H)), over steps of 0.1 in ln a (the largest max_dlna) from z = 60 to 0; H(a)
    against astropy; and the background term Omega_m H0^2 / (2 a^3) against Lambda - a''/a,
    with a''/a from a centred difference of a(t) (the difference's own error is ~1e-7)."""
    for z in (60.0, 10.0, 1.0, 0.1):
        t = cosmo.time(z)
        a = cosmo.scale_factor(t)
        assert a == pytest.approx(1.0 / (1.0 + z), rel=1e-10)
        assert cosmo.hubble_of_a(a) == pytest.approx(cosmo.hubble(z), rel=1e-12)
        a1 = a * np.exp(0.1)
        t1 = cosmo.time(1.0 / a1 - 1.0)
        want = quad(lambda x: 1.0 / (x ** 3 * cosmo.hubble_of_a(x)), a, a1, epsabs=0,
                    epsrel=1e-13)[0]
        assert cosmo.drift_factor(t, t1) == pytest.approx(want, rel=1e-12)
        dt = 1e-4 * t
        addot = (cosmo.scale_factor(t + dt) - 2 * a + cosmo.scale_factor(t - dt)) / dt ** 2
        assert cosmo.background_term(a) == pytest.approx(cosmo.lambda_term - addot / a,
                                                          rel=1e-5)


def test_growth_factor_matches_the_integral_solution():
    """colossus' D(z) against Heath (1977): D(a) proportional to H(a) int_0^a da'/(a' H(a'))^3,
    computed from astropy's H(z) (exact for matter + Lambda)."""
    def heath(z):
        a = 1.0 / (1.0 + z)
        e = lambda x: cosmo.astropy.efunc(1.0 / x - 1.0)
        return e(a) * quad(lambda x: 1.0 / (x * e(x)) ** 3, 1e-8, a, epsabs=0, epsrel=1e-10)[0]
    for z in (60.0, 5.0, 1.0):
        assert cosmo.growth(z) == pytest.approx(heath(z) / heath(0.0), rel=1e-4)
