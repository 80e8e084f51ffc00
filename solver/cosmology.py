"""The background cosmology (WMAP5, the paper's sec. 4: h = 0.72, Omega_m = 0.26, Omega_b = 0.044,
sigma_8 = 0.8, n_s = 0.96) in the code units of solver/units.py.

The cosmological runs integrate an isolated sphere in physical coordinates (GCD+ style), so the
only background term in the equations of motion is the cosmological constant's repulsion
(Friedmann's acceleration equation for a homogeneous sphere):

    d^2 r/dt^2 = -grad phi + Omega_Lambda H0^2 r,

and a(t) is needed only to label outputs. Ages, H(z) and a(t) come from astropy.cosmology
(FlatLambdaCDM, Tcmb0 = 0: matter and Lambda only, as the sphere's equations), the linear growth
factor and power spectrum from colossus with the same parameters (relativistic species off).
"""
import functools
from dataclasses import dataclass

import numpy as np
from astropy import units as u

from .units import COSMO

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

    @property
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

    def rho_crit(self, z):
        """Critical density 3 H(z)^2 / (8 pi G) in code units."""
        return 3.0 * self.hubble(z) ** 2 / (8.0 * np.pi * COSMO.G)

    def time(self, z):
        """Age of the universe at redshift z, in code time units."""
        return float(self.astropy.age(z).to_value(u.s) / COSMO.time.to_value(u.s))

    def redshift(self, t):
        """The redshift at age t (code units), the inverse of ``time``: for matter and Lambda
        a(t) = (Omega_m/Omega_L)^(1/3) sinh^(2/3)(3/2 sqrt(Omega_L) H0 t) (exact; the tests
        check it against astropy's ages)."""
        ol = self.omega_lambda
        a = (self.omega_m / ol) ** (1 / 3) * np.sinh(1.5 * np.sqrt(ol) * self.H0 * t) ** (2 / 3)
        z = 1.0 / a - 1.0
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
