"""The particle state: one structure of float64 arrays (SWIFT/GADGET style), plus the box.

Vectors are (N, 3) in 1, 2 and 3D (unused components are zero). During a step ``vel`` and ``u``
hold the kick (half-step) values used to drift; ``vel_pred``/``u_pred`` (and B, psi) are the values
predicted at the current time, which the force loops read, kept up to date only for the active
gas and their neighbours (timestep.predict). At synchronisation points (every output) the two
agree and the state is complete, the rates of the last evaluation included: a snapshot of it is
a checkpoint.
Gas comes first: particles [0, n_gas) are gas (SPH), the rest collisionless dark matter (GADGET
order), whose gas fields stay zero.
"""
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from .tree import permute_rows

FIELDS = {  # name: components (0 = scalar); the evolved and derived per-particle arrays
    "pos": 3, "vel": 3, "vel_pred": 3, "acc": 3,
    "mass": 0, "u": 0, "u_pred": 0, "dudt": 0,
    "soft": 0, "phi": 0, "acc_grav": 3,  # self-gravity: softening, potential, its acceleration
    "acc_long": 3, "phi_long": 0,  # TreePM: the long-range part of the current PM step
    "h": 0, "rho": 0, "omega": 0, "divv": 0,
    "acc_hydro": 3, "vsig": 0, "lap_u": 0,  # of the gas's last SPH evaluation (hydro and MHD)
    "alpha": 0, "alpha_u": 0,
    "B": 3, "B_pred": 3, "dBdt": 3, "psi": 0, "psi_pred": 0, "dpsidt": 0,  # MHD (zero in hydro)
    "alpha_B": 0, "divB": 0,
}
INT_FIELDS = {"ids": np.int64, "ti_begin": np.int64, "ti_step": np.int64, "timebin": np.int8,
              "frozen": np.bool_}


@dataclass
class Box:
    """Domain: lower corner, edge lengths and periodicity per axis (unused axes: not periodic)."""
    ndim: int
    lo: np.ndarray
    size: np.ndarray
    periodic: np.ndarray

    @classmethod
    def make(cls, ndim, lo, hi, periodic=True):
        lo3 = np.zeros(3)
        size3 = np.ones(3)
        per = np.zeros(3, np.bool_)
        lo3[:ndim] = lo[:ndim]
        size3[:ndim] = np.asarray(hi[:ndim], float) - np.asarray(lo[:ndim], float)
        per[:ndim] = np.broadcast_to(np.asarray(periodic, np.bool_), (3,))[:ndim]
        return cls(ndim, lo3, size3, per)

    def wrap(self, pos):
        """Periodic axes: positions outside [lo, lo + size) mapped back into it."""
        _wrap(pos, self.lo, self.size, self.periodic)


@njit(cache=True, parallel=True)
def _wrap(pos, lo, size, periodic):
    """Touches only the positions outside the box (a pass over every position with np.mod cost
    5 ms a step at 1e5 particles, the largest O(N) term of a step with 1% active)."""
    for i in prange(pos.shape[0]):
        for k in range(3):
            if periodic[k] and not lo[k] <= pos[i, k] < lo[k] + size[k]:
                pos[i, k] = lo[k] + np.mod(pos[i, k] - lo[k], size[k])
                if pos[i, k] >= lo[k] + size[k]:  # a tiny negative offset rounds up to size
                    pos[i, k] = lo[k]


@njit(cache=True, parallel=True)
def all_finite(x):
    """Whether every value of the 1D array x is finite (numpy's isfinite(x).all() builds an
    N-sized mask: a third of a millisecond per step at 1e5 positions)."""
    bad = 0
    for i in prange(x.shape[0]):
        if not np.isfinite(x[i]):
            bad += 1
    return bad == 0


@dataclass
class State:
    box: Box
    gamma: float
    time: float = 0.0
    n_gas: int = 0
    arrays: dict = field(default_factory=dict)

    @classmethod
    def allocate(cls, n, box, gamma, n_gas=None):
        """``n`` particles, of which the first ``n_gas`` (default all) are gas."""
        s = cls(box=box, gamma=gamma, n_gas=n if n_gas is None else n_gas)
        for name, comps in FIELDS.items():
            s.arrays[name] = np.zeros((n, comps) if comps else n)
        for name, dtype in INT_FIELDS.items():
            s.arrays[name] = np.zeros(n, dtype)
        s.arrays["ids"][:] = np.arange(n)
        return s

    def __getattr__(self, name):
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(name) from None

    def __setattr__(self, name, value):
        arrays = self.__dict__.get("arrays")
        if arrays is not None and name in arrays:  # `st.u += du` must update the array in place
            arrays[name][...] = value
        else:
            object.__setattr__(self, name, value)

    @property
    def n(self):
        return self.arrays["mass"].shape[0]

    @property
    def gas(self):
        return slice(0, self.n_gas)

    def reorder(self, order):
        """Permute the first len(order) particles of every array, a[:k] = a[order] (the gas,
        after the SPH tree's sort); the rest keep their places. A parallel gather
        (tree.permute_rows): numpy's a[order] of every array of the whole state took 13 ms at
        75,776 particles and 129 ms at 640,640, most of a sort (benchmarks/SPH.md)."""
        for name, a in self.arrays.items():
            out = np.empty_like(a)
            permute_rows(a.reshape(a.shape[0], -1), order, out.reshape(a.shape[0], -1))
            self.arrays[name] = out

    def pressure(self):
        """P = (gamma - 1) rho u of the gas."""
        g = self.gas
        return (self.gamma - 1.0) * self.rho[g] * self.u[g]

    def fast_speed(self):
        """Isotropic fast magnetosonic speed sqrt(c^2 + B^2/rho) (mu0 = 1) of the gas."""
        g = self.gas
        c2 = self.gamma * (self.gamma - 1.0) * np.maximum(self.u[g], 0.0)
        return np.sqrt(c2 + np.sum(self.B[g] ** 2, axis=1) / self.rho[g])

    def divb_error(self):
        """log10(h |div B| / |B|) of the gas, the paper's eq. 8 (nan where B = 0)."""
        g = self.gas
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.log10(self.h[g] * np.abs(self.divB[g]) / np.linalg.norm(self.B[g], axis=1))

    def energies(self):
        """Kinetic (all particles), thermal, magnetic and cleaning (psi^2/(2 rho v_M^2)) energy
        (gas) and momentum; exact at synchronisation points."""
        m = self.mass
        g = self.gas
        ekin = 0.5 * np.sum(m * np.sum(self.vel ** 2, axis=1))
        eth = np.sum(m[g] * self.u[g])
        emag = 0.5 * np.sum(m[g] * np.sum(self.B[g] ** 2, axis=1) / self.rho[g])
        with np.errstate(divide="ignore", invalid="ignore"):
            epsi = 0.5 * np.sum(np.where(self.psi[g] != 0.0, m[g] * self.psi[g] ** 2 /
                                         (self.rho[g] * self.fast_speed() ** 2), 0.0))
        mom = np.sum(m[:, None] * self.vel, axis=0)
        return {"kinetic_energy": ekin, "thermal_energy": eth, "magnetic_energy": emag,
                "psi_energy": epsi, "momentum": mom}
