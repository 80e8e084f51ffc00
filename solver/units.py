"""The code unit systems, and astropy at the edges.

Idealised tests run in dimensionless code units (G = 1 where gravity is on; magnetic pressure
B^2/2, i.e. mu0 = 1), written to snapshots as the nominal cgs system IDEALISED (1 cm, 1 g,
1 cm/s, so 1 code unit of B is sqrt(4 pi) gauss). Cosmological runs use physical (not comoving)
units:

    length kpc, mass 1e10 Msun, velocity km/s  ->  time kpc/(km/s) = 0.9778 Gyr,
    G = 43009.2 kpc (km/s)^2 / (1e10 Msun),
    B_code such that the magnetic pressure is B_code^2/2 in code units, so that
    B [gauss] = sqrt(4 pi P_unit) B_code with P_unit = M / (L T^2) in cgs (Gaussian units:
    magnetic pressure B^2 / 8 pi).

Everything numerical inside the solver is in code units; these helpers convert at the edges.
"""
from dataclasses import dataclass

import numpy as np
from astropy import constants as const
from astropy import units as u


@dataclass(frozen=True)
class UnitSystem:
    length: u.Quantity
    mass: u.Quantity
    velocity: u.Quantity

    @property
    def time(self):
        return (self.length / self.velocity).to(u.s)

    @property
    def G(self):
        """Newton's constant in code units."""
        return float((const.G * self.mass * self.time ** 2 / self.length ** 3).decompose())

    @property
    def pressure_cgs(self):
        return float((self.mass / (self.length * self.time ** 2)).cgs.value)

    @property
    def magnetic_field_gauss(self):
        """Gauss per code unit of B (magnetic pressure B^2/2 in code units)."""
        return float(np.sqrt(4.0 * np.pi * self.pressure_cgs))

    @property
    def snapshot_attrs(self):
        """The /Units group of a snapshot (contracts.md)."""
        return {"UnitLength_in_cm": float(self.length.to_value(u.cm)),
                "UnitMass_in_g": float(self.mass.to_value(u.g)),
                "UnitVelocity_in_cm_per_s": float(self.velocity.to_value(u.cm / u.s)),
                "UnitTime_in_s": float(self.time.to_value(u.s)),
                "UnitMagneticField_in_gauss": self.magnetic_field_gauss}

    def to_code(self, quantity):
        """A quantity of length, mass, velocity, time, density, energy per mass, magnetic field
        or diffusivity (cm^2/s) as a float in code units."""
        q = u.Quantity(quantity)
        if q.unit.physical_type == "magnetic flux density":
            return float(q.to_value(u.G)) / self.magnetic_field_gauss
        base = {u.kpc.physical_type: self.length, u.g.physical_type: self.mass,
                u.s.physical_type: self.time}
        powers = q.unit.decompose().powers
        bases = q.unit.decompose().bases
        scale = 1.0 * u.dimensionless_unscaled
        for b, pw in zip(bases, powers):
            scale = scale * base[b.physical_type] ** pw
        return float((q / scale).decompose())


COSMO = UnitSystem(1.0 * u.kpc, 1e10 * u.Msun, 1.0 * u.km / u.s)
IDEALISED = UnitSystem(1.0 * u.cm, 1.0 * u.g, 1.0 * u.cm / u.s)

# The cosmological gas is fully ionised hydrogen (the paper's sec. 4.3): mean molecular weight
# 1/2, so u = kT / ((gamma - 1) mu m_p).
MEAN_MOLECULAR_WEIGHT = 0.5


def specific_energy(temperature_K, gamma=5.0 / 3.0):
    """Specific internal energy (code units of COSMO) of gas at temperature T (K)."""
    e = const.k_B * temperature_K * u.K / ((gamma - 1.0) * MEAN_MOLECULAR_WEIGHT * const.m_p)
    return COSMO.to_code(e)


def temperature(u_code, gamma=5.0 / 3.0):
    """Temperature (K) of gas of specific internal energy u (code units of COSMO)."""
    return np.asarray(u_code) / specific_energy(1.0, gamma)
