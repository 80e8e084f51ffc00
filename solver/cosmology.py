"""The background cosmology (WMAP5, the paper's sec. 4: h = 0.72, Omega_m = 0.26, Omega_b = 0.044,
sigma_8 = 0.8, n_s = 0.96) in the code units of solver/units.py.

The cosmological runs integrate an isolated sphere in physical coordinates r (GCD+ style):

    d^2 r/dt^2 = -grad phi + Omega_Lambda H0^2 r.

A homogeneous sphere follows r = a(t) x (Friedmann's acceleration equation,
a''/a = H0^2 (Omega_L - Omega_m / (2 a^3))), so the integrator (solver/integrate.py) moves the
Hubble flow exactly and steps only the peculiar motion, as comoving codes do (GADGET-2,
Springel 2005 sec. 3): with x = r/a and the canonical momentum p = a (v - H r),

    dx/dt = p / a^2,    dp/dt = a^2 [-grad phi + Omega_m H0^2 r / (2 a^3)] / a,

where the bracket is the peculiar acceleration: the sphere's gravity minus that of the uniform
background (4 pi G rho_m / 3 = Omega_m H0^2 / (2 a^3) per unit radius) and the Lambda term
cancelled against a''/a. Ages, H(z) and a(t) come from astropy.cosmology
(FlatLambdaCDM, Tcmb0 = 0: matter and Lambda only, as the sphere's equations), the linear growth
factor and power spectrum from colossus with the same parameters (relativistic species off).
"""
import functools
from dataclasses import dataclass

import numpy as np
from astropy import units as u

from .units import COSMO

_GAUSS8 = np.polynomial.legendre.leggauss(8)
WMAP5 = {"h": 0.72, "omega_m": 0.26, "omega_b": 0.044, "sigma8": 0.8, "n_s": 0.96}


@dataclass(frozen=True)
class Cosmology:
    h: float = WMAP5["h"]
    omega_m: float = WMAP5["omega_m"]
    omega_b: float = WMAP5["omega_b"]
    sigma8: float = WMAP5["sigma8"]
    n_s: float = WMAP5["n_s"]

    @functools.cached_property
    def astropy(self):
        """astropy's FlatLambdaCDM of these parameters (imported here: the import takes a
        second, which every analysis job that needs no ages would pay)."""
        from astropy.cosmology import FlatLambdaCDM
        return FlatLambdaCDM(H0=100.0 * self.h, Om0=self.omega_m, Ob0=self.omega_b, Tcmb0=0.0)

    @property
    def omega_lambda(self):
        return 1.0 - self.omega_m

    @functools.cached_property
    def H0(self):
        """H0 in code units (1 / code time)."""
        return float((self.astropy.H0 * COSMO.time).decompose())

    def hubble(self, z):
        """H(z) in code units."""
        return self.H0 * self.astropy.efunc(z)

    @property
    def lambda_term(self):
        """Omega_Lambda H0^2: the acceleration per unit radius of the cosmological constant."""
        return self.omega_lambda * self.H0 ** 2

    def scale_factor(self, t):
        """a(t) = (Omega_m/Omega_L)^(1/3) sinh^(2/3)(3/2 sqrt(Omega_L) H0 t), exact for matter
        and Lambda."""
        ol = self.omega_lambda
        return (self.omega_m / ol) ** (1 / 3) * np.sinh(1.5 * np.sqrt(ol) * self.H0 * t) ** (2 / 3)

    def hubble_of_a(self, a):
        """H = H0 sqrt(Omega_m a^-3 + Omega_L) (the same as hubble(1/a - 1), without astropy:
        the integrator asks at every step)."""
        return self.H0 * np.sqrt(self.omega_m / a ** 3 + self.omega_lambda)

    def drift_factor(self, t0, t1):
        """The comoving drift factor int_t0^t1 dt / a^2 (GADGET-2's), by 8-point Gauss-Legendre
        quadrature: a^-2 is smooth on any step, and for a step of 0.1 in ln a the rule is exact
        to 1e-15 (tests/test_cosmology.py)."""
        x, w = _GAUSS8
        half = 0.5 * (t1 - t0)
        return half * float(np.sum(w / self.scale_factor(t0 + half * (x + 1.0)) ** 2))

    def background_term(self, a):
        """Omega_m H0^2 / (2 a^3): per unit radius, the acceleration that turns the sphere's
        gravity and the Lambda term into the peculiar acceleration (Lambda - a''/a; module
        docstring)."""
        return 0.5 * self.omega_m * self.H0 ** 2 / a ** 3

    def rho_crit(self, z):
        """Critical density 3 H(z)^2 / (8 pi G) in code units."""
        return 3.0 * self.hubble(z) ** 2 / (8.0 * np.pi * COSMO.G)

    def time(self, z):
        """Age of the universe at redshift z, in code time units."""
        return float(self.astropy.age(z).to_value(u.s) / COSMO.time.to_value(u.s))

    def redshift(self, t):
        """The redshift at age t (code units), the inverse of ``time`` (scale_factor; the tests
        check it against astropy's ages)."""
        z = 1.0 / self.scale_factor(t) - 1.0
        return 0.0 if abs(z) < 1e-12 else float(z)

    @functools.cached_property
    def colossus(self):
        """The colossus cosmology of these parameters (growth factor, power spectrum)."""
        from colossus.cosmology import cosmology
        return cosmology.setCosmology(
            f"wmap5_h{self.h}", params={"flat": True, "H0": 100.0 * self.h, "Om0": self.omega_m,
                                        "Ob0": self.omega_b, "sigma8": self.sigma8,
                                        "ns": self.n_s, "relspecies": False},
            persistence="")

    def growth(self, z):
        """Linear growth factor D(z), normalised to D(0) = 1 (colossus)."""
        return float(self.colossus.growthFactor(z))

    def growth_rate(self, z):
        """f = dln D / dln a, by a centred difference in ln a."""
        e = 1e-4
        za, zb = (1 + z) * np.exp(e) - 1, (1 + z) * np.exp(-e) - 1
        return (np.log(self.growth(zb)) - np.log(self.growth(za))) / (2 * e)

    def gas_temperature(self, z):
        """Mean gas temperature (K) after thermal decoupling from the CMB: adiabatic,
        T = T_CMB,0 (1 + z)^2 / (1 + z_t), z_t = 137 (Omega_b h^2 / 0.022)^(2/5) (Loeb &
        Furlanetto 2013, eq. 2.21), T_CMB,0 = 2.7255 K (Fixsen 2009)."""
        z_t = 137.0 * (self.omega_b * self.h ** 2 / 0.022) ** 0.4
        return 2.7255 * (1.0 + z) ** 2 / (1.0 + z_t)

    def snapshot_attrs(self, z):
        """Header attributes of a cosmological snapshot (contracts.md)."""
        return {"Redshift": float(z), "ScaleFactor": 1.0 / (1.0 + z), "HubbleParam": self.h,
                "Omega0": self.omega_m, "OmegaLambda": self.omega_lambda,
                "OmegaBaryon": self.omega_b}
