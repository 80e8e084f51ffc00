"""An isolated sphere in the expanding universe, uniform or with a Zel'dovich (1970) plane-wave
perturbation: the cosmological tests of the integrator (physical coordinates, Hubble flow,
Lambda term, comoving softening, frozen-in field).

A sphere of comoving radius R (Mpc/h) at the mean matter density, a cubic lattice of
``resolution`` cells across its diameter; dark matter of mass fraction (Omega_m - Omega_b)/Omega_m
and, with ``gas``, gas of fraction Omega_b/Omega_m on the same lattice shifted by half a cell
(the pairs keep their centre of mass). Zel'dovich displacement along x of the comoving lattice
point q (D normalised to D(0) = 1, shell crossing at z_caustic):

    x = q - D(z)/D(z_c) sin(k q_x)/k,   v = H r + a dx/dt,  a dx/dt = -a H f D/D(z_c) sin(k q_x)/k,

with f = dln D/dln a, k = 2 pi / wavelength (comoving); ``z_caustic`` null gives the uniform
sphere, which must expand as a(t). The gas is cold (T from the CMB-coupled value is irrelevant to
these tests: u = 1e-6 (km/s)^2) and carries a uniform seed field B_x = B_comoving (1 + z)^2
(physical), which a frozen-in field keeps as B proportional to a^-2.
"""
import numpy as np
from astropy import units as u

from ..cosmology import Cosmology
from ..params import Key, number, optional
from ..state import Box, State
from ..units import COSMO
from .lattice import cubic

KEYS = {
    "radius_mpc_h": Key(10.0, "a number > 0 (comoving radius, Mpc/h)", number(0, lo_open=True)),
    "z_caustic": Key(None, "null (uniform sphere) or a redshift >= 0 of shell crossing",
                     optional(number(0))),
    "wavelength_mpc_h": Key(10.0, "a number > 0 (comoving, Mpc/h)", number(0, lo_open=True)),
    "gas": Key(True, "true or false (a gas component beside the dark matter)",
               lambda v: isinstance(v, bool)),
    "B_comoving_gauss": Key(0.0, "a number (comoving seed field B_x, gauss)", number()),
    "softening_fraction": Key(0.05, "a number > 0 (softening / comoving lattice spacing)",
                              number(0, lo_open=True)),
}
DEFAULTS = {"dimension": 3, "gravity": True, "G": COSMO.G, "z_start": 60.0, "z_end": 0.0,
            "pm_mesh": 64, "resolution": 16, "scheme": "hydro", "n_diagnostics": 100}


def comoving_lattice(p):
    """Comoving lattice points q (kpc) inside the sphere, and the spacing."""
    h = p["cosmology"]["h"]
    radius = COSMO.to_code(p["radius_mpc_h"] / h * u.Mpc)
    n = p["resolution"]
    q = cubic([n, n, n], [-radius] * 3, [radius] * 3)
    return q[np.linalg.norm(q, axis=1) < radius], 2.0 * radius / n


def displacement(q, p, cosmo, z):
    """Comoving Zel'dovich displacement (N, 3) of lattice points q at redshift z."""
    s = np.zeros_like(q)
    if p["z_caustic"] is not None:
        k = 2.0 * np.pi / COSMO.to_code(p["wavelength_mpc_h"] / p["cosmology"]["h"] * u.Mpc)
        s[:, 0] = -cosmo.growth(z) / cosmo.growth(p["z_caustic"]) * np.sin(k * q[:, 0]) / k
    return s


def make_state(p):
    cosmo = Cosmology(**p["cosmology"])
    z = p["z_start"]
    a = 1.0 / (1.0 + z)
    q, dq = comoving_lattice(p)
    fb = cosmo.omega_b / cosmo.omega_m if p["gas"] else 0.0
    m_cell = cosmo.omega_m * cosmo.rho_crit(0.0) * dq ** 3  # comoving mean matter density
    parts = []  # (lattice points, mass fraction, offset sign)
    if fb:
        parts.append((q, fb, 1.0))
    parts.append((q, 1.0 - fb, -1.0 if fb else 0.0))
    n_gas = len(q) if fb else 0
    # an open domain; its nominal box (BoxSize) holds the sphere at every z >= 0
    extent = 2.0 * np.abs(q).max()
    box = Box.make(3, [-extent] * 3, [extent] * 3, periodic=False)
    st = State.allocate(len(q) * len(parts), box, p["gamma"], n_gas=n_gas)
    H = cosmo.hubble(z)
    f = cosmo.growth_rate(z)
    for i, (qq, frac, sign) in enumerate(parts):
        # pairs offset by +- half a cell diagonal, weighted so the pair's centre of mass is q
        other = 1.0 - frac
        qs = qq + sign * 0.5 * dq * (other if fb else 0.0) * np.array([1.0, 1.0, 1.0])
        s = displacement(qs, p, cosmo, z)
        sl = slice(i * len(q), (i + 1) * len(q))
        st.pos[sl] = a * (qs + s)
        st.vel[sl] = H * st.pos[sl] + a * H * f * s
        st.mass[sl] = frac * m_cell
    st.soft[:] = p["softening_fraction"] * dq
    if n_gas:
        g = st.gas
        rho = cosmo.omega_b * cosmo.rho_crit(0.0) / a ** 3
        st.rho[g] = rho
        st.h[g] = p["hfact"] * (st.mass[g] / rho) ** (1.0 / 3.0)
        st.omega[g] = 1.0
        st.u[g] = 1e-6
        st.alpha[g] = p["alpha_av_min"]
        st.B[g, 0] = COSMO.to_code(p["B_comoving_gauss"] * u.G) / a ** 2
    return st
