"""Gaussian random fields on nested grids, in the manner of GRAFIC2 (Bertschinger 2001).

The linear density contrast at z_start has the power spectrum of colossus (Eisenstein & Hu 1998
transfer function, normalised to sigma_8 at z = 0) times D(z_start)^2. On a grid of spacing dx,
a unit white noise w (one N(0, 1) value a cell) gives the field

    delta_k = w_k sqrt(P(k) / dx^3)        (discrete FFT w_k; <|delta(k)|^2> = V P(k)),

and the Zel'dovich displacement psi_k = i k delta_k / k^2 (so delta = -div psi), comoving;
the peculiar velocity is v = a H f psi (f = dln D/dln a). 2LPT is not applied: at z_start = 60
its displacement is ~1e-3 of the first-order one.

Levels. Level 0 is the periodic parent grid of n0^3 cells; level l refines level l-1 by an
integer ratio over a sub-box (its region). The white noise is hierarchical: a level-l cell's
value is g - <g>_block + w_parent / r^{3/2}, with g an N(0, 1) value drawn from a counter-based
hash of (seed, level, global cell index) and <g>_block the mean over the parent's r^3 children.
So the block average (times r^{3/2}) of the fine noise is exactly the coarse noise, the fine
noise is again unit white noise, and any cell's value is independent of the region drawn: a
full-box realisation at the finest spacing is made of the same noise. (Hand-made because numpy's
generators cannot give a cell's value from its index without drawing the whole grid.)

The field at level L is spliced in Fourier space (Bertschinger's scheme, with weights that keep
the power exact). In units of sqrt(P), level l's field is F_l = W_l F_{l-1} + V_l w_l (F_0 = w_0),
so level m's noise enters level L's field with the weight

    a_{L,m}(k) = V_m prod_{j=m+1..L} W_j,                                   (V_0 = 1)

W_l(k) a cosine taper from 1 to 0 between 1/4 and 3/4 of level l-1's Nyquist wavenumber k_N:
below the taper a level holds its parent's modes unchanged, above it its own noise's. The fine
noise is the coarse one plus block-mean-free noise, so at the same k the two correlate by
c_l(k) = prod_i sin(r t_i) / (r sin t_i) (t_i = k_i dx_l / 2, r the ratio), and the parent's
field F_{l-1} with w_l by C_l = sum_m a_{l-1,m} prod_{j=m+1..l} c_j. A fine weight of 1 - W_l
(GRAFIC2's, used here before) then leaves W^2 + (1 - W)^2 + 2 W (1 - W) C < 1 of the power in
the taper (3.4% low, benchmarks/ICS.md); V_l = -W_l C_l + sqrt(1 - W_l^2 (1 - C_l^2)) makes
E|F_l|^2 = 1 at every k, with the parent's share W_l, and so its modes, kept. The coarse bands
are evaluated at the fine cell centres exactly, as the trigonometric polynomials their FFTs
define (``_sample``; cubic splines lost another 0.7%). Each region's FFT treats it as periodic;
the wrap-around errors stay in its margin of (at least) 8 parent cells, where no particles of
the level are placed (solver/ics/zoom.py).
"""
from dataclasses import dataclass

import numba
import numpy as np

from ..cosmology import Cosmology

MARGIN = 8  # parent cells around a refined region


@numba.njit(cache=True)
def _mix(x):
    """splitmix64 finaliser: a well-mixed 64-bit hash of x."""
    x = x + np.uint64(0x9E3779B97F4A7C15)
    x = (x ^ (x >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    x = (x ^ (x >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return x ^ (x >> np.uint64(31))


@numba.njit(cache=True, parallel=True)
def hashed_normals(seed, level, n_global, lo, shape):
    """N(0, 1) values of the cells lo .. lo + shape of a periodic n_global^3 grid, each a pure
    function of (seed, level, global index) (Box-Muller on two hashed uniforms)."""
    out = np.empty((shape[0], shape[1], shape[2]))
    key = _mix(np.uint64(seed) * np.uint64(1000003) + np.uint64(level))
    scale = 1.0 / 9007199254740992.0  # 2^-53
    for i in numba.prange(shape[0]):
        gi = (lo[0] + i) % n_global
        for j in range(shape[1]):
            gj = (lo[1] + j) % n_global
            for k in range(shape[2]):
                gk = (lo[2] + k) % n_global
                idx = np.uint64((gi * n_global + gj) * n_global + gk)
                h1 = _mix(key ^ (np.uint64(2) * idx))
                h2 = _mix(key ^ (np.uint64(2) * idx + np.uint64(1)))
                u1 = ((h1 >> np.uint64(11)) + 0.5) * scale
                u2 = (h2 >> np.uint64(11)) * scale
                out[i, j, k] = np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)
    return out


@dataclass(frozen=True)
class Grid:
    """A level's region: ``factor`` = refinement relative to level 0 (cumulative), ``lo`` and
    ``shape`` in the level's global cell indices (global grid n0*factor per side, periodic)."""
    level: int
    factor: int
    lo: tuple
    shape: tuple

    def dx(self, box, n0):
        return box / (n0 * self.factor)


def level_noise(seed, n0, grids, level, lo=None, shape=None):
    """Hierarchical unit white noise of ``level`` on cells lo .. lo+shape (default its region)."""
    g = grids[level]
    lo = np.asarray(g.lo if lo is None else lo, np.int64)
    shape = np.asarray(g.shape if shape is None else shape, np.int64)
    if level == 0:
        return hashed_normals(seed, 0, n0, lo, shape)
    r = g.factor // grids[level - 1].factor
    plo = np.floor_divide(lo, r)
    pshape = -np.floor_divide(-(lo + shape), r) - plo
    parent = level_noise(seed, n0, grids, level - 1, plo, pshape)
    fine = hashed_normals(seed, level, n0 * g.factor, plo * r, pshape * r)
    blocks = fine.reshape(pshape[0], r, pshape[1], r, pshape[2], r)
    blocks += (parent / r ** 1.5 - blocks.mean(axis=(1, 3, 5)))[:, None, :, None, :, None]
    s = lo - plo * r
    return fine[s[0]:s[0] + shape[0], s[1]:s[1] + shape[1], s[2]:s[2] + shape[2]]


def taper(k, k_nyquist_parent):
    """W(k): 1 below k_N/4, 0 above 3 k_N/4 of the parent level, a cosine in between."""
    x = np.clip((k / k_nyquist_parent - 0.25) / 0.5, 0.0, 1.0)
    return 0.5 * (1.0 + np.cos(np.pi * x))


def power_spectrum(cosmo, z):
    """Linear P(k) at redshift z: a function of k in h/Mpc giving (Mpc/h)^3 (colossus,
    Eisenstein & Hu 1998, sigma_8 normalised, scaled by D(z)^2 with D(0) = 1)."""
    c = cosmo.colossus
    d2 = cosmo.growth(z) ** 2

    def p(k):
        out = np.zeros_like(k)
        pos = k > 0
        out[pos] = c.matterPowerSpectrum(k[pos], z=0.0, model="eisenstein98") * d2
        return out
    return p


def _wavenumbers(shape, dx):
    return np.meshgrid(*(2 * np.pi * np.fft.fftfreq(n, dx) for n in shape), indexing="ij",
                       sparse=True)


def coherence(kx, ky, kz, dx, r):
    """c(k) = prod_i sin(r t_i) / (r sin t_i), t_i = k_i dx / 2: the correlation at wavevector k
    of a level's unit white noise (cells dx) with its parent's (cells r dx), each parent value
    being its block's mean times r^{3/2} (level_noise)."""
    out = 1.0
    for ki in (kx, ky, kz):
        t = 0.5 * ki * dx
        s = np.sin(t)
        small = np.abs(s) < 1e-12
        out = out * np.where(small, 1.0, np.sin(r * t) / (r * np.where(small, 1.0, s)))
    return out


def splice_weights(grids, box, n0, k):
    """Level by level (L = 0, 1, ...), the list [a_{L,0}, ..., a_{L,L}] of the weights of the
    levels' noises in level L's field (module docstring) at the wavevectors k = (kx, ky, kz);
    a generator, so only two levels' lists are held at a time."""
    kx, ky, kz = k
    kk = np.sqrt(kx ** 2 + ky ** 2 + kz ** 2)
    c = [None] + [coherence(kx, ky, kz, g.dx(box, n0), g.factor // parent.factor)
                  for parent, g in zip(grids, grids[1:])]
    a = [1.0]
    yield a
    for l in range(1, len(grids)):
        w = taper(kk, np.pi / grids[l - 1].dx(box, n0))
        corr = 0.0  # C_l = sum_m a_{l-1,m} prod_{j=m+1..l} c_j, by Horner from m = 0 up
        for m in range(l):
            corr = (corr + a[m]) * c[m + 1]
        v = -w * corr + np.sqrt(np.maximum(1.0 - w ** 2 * (1.0 - corr ** 2), 0.0))
        a = [am * w for am in a] + [v]
        yield a


@dataclass
class Realisation:
    """The spliced fields (delta, psi_x, psi_y, psi_z; psi in comoving Mpc/h) on every level's
    region, for a box of side ``box`` (Mpc/h) with a parent grid of n0^3 cells."""
    box: float
    n0: int
    grids: list
    fields: list

    def dx(self, level):
        return self.grids[level].dx(self.box, self.n0)


def _dft_matrix(n, x):
    """E[j, m] = exp(2 pi i k_m x_j / n) / n, k_m the FFT's integer frequencies of n points: the
    inverse DFT of a periodic n-point grid evaluated at x (in cells from its first centre)."""
    k = np.fft.fftfreq(n) * n
    return np.exp(2j * np.pi * np.outer(x, k) / n) / n


def _sample(coeffs, grid_from, grid_to):
    """The field whose FFT on grid_from is ``coeffs`` at the cell centres of grid_to: its
    trigonometric polynomial, summed axis by axis (exact: a band spliced into a finer level has
    no power at grid_from's Nyquist wavenumber; memory: one grid_to slab times grid_from's
    cross-section)."""
    ratio = grid_to.factor / grid_from.factor
    mats = [_dft_matrix(n, (np.arange(lo, lo + m) + 0.5) / ratio - 0.5 - lo_f)
            for n, lo, m, lo_f in zip(grid_from.shape, grid_to.lo, grid_to.shape, grid_from.lo)]
    c = np.tensordot(mats[0], coeffs, (1, 0))  # (x, j, k)
    c = np.tensordot(c, mats[1], (1, 1))  # (x, k, y)
    return np.tensordot(c, mats[2], (1, 1)).real  # (x, y, z)


def realise(seed, box, n0, grids, cosmo=None, z=60.0):
    """The spliced linear fields on every level (see the module docstring): box in Mpc/h.

    Each level's noise is transformed once; its band in level L's field, a_{L,m} delta_k and the
    displacement i k delta_k / k^2, is transformed back on its own level (L = m) or evaluated at
    level L's cell centres from its modes (``_sample``)."""
    cosmo = cosmo or Cosmology()
    pk = power_spectrum(cosmo, z)
    fields = [np.zeros((4, *g.shape)) for g in grids]
    for m, g in enumerate(grids):
        dx = g.dx(box, n0)
        kx, ky, kz = _wavenumbers(g.shape, dx)
        k2 = kx ** 2 + ky ** 2 + kz ** 2
        delta_k = np.fft.fftn(level_noise(seed, n0, grids, m)) * np.sqrt(pk(np.sqrt(k2)) / dx ** 3)
        k2 = np.where(k2 > 0, k2, 1.0)
        for level, a in enumerate(splice_weights(grids, box, n0, (kx, ky, kz))):
            if level < m:
                continue
            band = delta_k * a[m]
            for f, c in zip(fields[level], (band, *(band * (1j * ki / k2) for ki in (kx, ky, kz)))):
                f += np.fft.ifftn(c).real if level == m else _sample(c, g, grids[level])
    return Realisation(box, n0, list(grids), fields)
