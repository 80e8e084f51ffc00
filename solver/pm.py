"""The long-range half of TreePM gravity for isolated domains: a particle mesh with zero padding
(Hockney & Eastwood 1988, ch. 5-6; GADGET-2's non-periodic PM, Springel 2005, sec. 3).

Split. The Newtonian potential -G m/r of a pair is split at the scale r_s into
    long  -G m erf(r / 2 r_s) / r    (smooth: its Fourier transform is exp(-k^2 r_s^2) 4 pi / k^2)
    short -G m erfc(r / 2 r_s) / r   (negligible beyond a few r_s: solver/gravity.py's walk)
The long part is computed here on a cubic mesh of n^3 cells placed around all the particles at
every call (MARGIN empty cells each side, so it follows an expanding or collapsing domain):
    assignment   the cubic B-spline (PCS, Hockney & Eastwood's fourth order), 4^3 cells
    convolution  with the long-range kernel sampled on the (2n)^3 zero-padded mesh (isolated
                 boundaries: the padding makes the cyclic convolution exact on the n^3 cells),
                 the squared assignment window divided out in k-space (GADGET-2's deconvolution)
    gradient     six-point centred differences (error (k dx)^6 / 140)
    interpolation PCS again (the assignment's stencil: no net self-force, by symmetry)
with r_s = SMOOTHING = 1.5 cells. Choices against GADGET-2's (CIC, four-point differences,
1.25 cells), measured (benchmarks/GRAVITY.md): CIC aliases a lattice whose spacing is near the
cell size into spurious long-range forces (radial biases of 5e-4 to 1e-3 on a lattice sphere,
PCS 1e-5), and four-point differences at 1.25 cells left 3.8e-3 of the long-range force on the
laptop zoom at z = 0 (this: 3.6e-4).

Why: on the nearly homogeneous matter of cosmological initial conditions the force on a particle
is the small residue of large cancelling contributions, and a tree's truncation errors bias that
residue (solver/gravity.py). The mesh convolves the density exactly, so the homogeneous
background costs no accuracy, and the tree sums only the short range.

Written here: no maintained Python package does non-periodic PM with a custom split kernel
(pmwd and nbodykit are periodic; pyfftw would add a compiled dependency for no gain over
scipy.fft). The transforms are scipy.fft's, pruned: the zero-padded 7/8 of the input are not
transformed, and only the n^3 valid cells of the output are transformed back.
"""
import math

import numpy as np
import scipy.fft as sfft
from scipy.special import erf
from numba import njit, prange

SMOOTHING = 1.5   # r_s in mesh cells
ORDER = 4         # assignment order: the cubic B-spline (PCS), 4 cells a dimension
MARGIN = 5        # cells between the particles and the mesh edge (PCS + six-point gradient)


@njit(cache=True, inline="always")
def _pcs(u, w):
    """PCS weights of four cells, from the returned first index, at mesh coordinate u (cell
    centres at integers)."""
    i = int(math.floor(u))
    f = u - i
    g = 1.0 - f
    w[0] = g * g * g / 6.0
    w[1] = (4.0 - 6.0 * f * f + 3.0 * f * f * f) / 6.0
    w[2] = (4.0 - 6.0 * g * g + 3.0 * g * g * g) / 6.0
    w[3] = f * f * f / 6.0
    return i - 1


@njit(cache=True)
def _assign(pos, mass, order, lo, inv_cell, rho):
    """PCS mass assignment: mass per cell (cell centres at lo + (i + 1/2) cell), summed over the
    particles in ``order``."""
    rho[...] = 0.0
    wx = np.empty(4)
    wy = np.empty(4)
    wz = np.empty(4)
    for p in order:
        i = _pcs((pos[p, 0] - lo[0]) * inv_cell - 0.5, wx)
        j = _pcs((pos[p, 1] - lo[1]) * inv_cell - 0.5, wy)
        k = _pcs((pos[p, 2] - lo[2]) * inv_cell - 0.5, wz)
        m = mass[p]
        for a in range(4):
            for b in range(4):
                mab = m * wx[a] * wy[b]
                for c in range(4):
                    rho[i + a, j + b, k + c] += mab * wz[c]


FD = (0.75, -0.15, 1.0 / 60.0)  # six-point centred first derivative: error (k dx)^6 / 140


@njit(cache=True, parallel=True)
def _gradient(phi, grad):
    """-grad phi (per cell) by six-point centred differences, where the stencil fits."""
    n = phi.shape[0]
    c1, c2, c3 = FD
    grad[...] = 0.0
    for i in prange(3, n - 3):
        for j in range(3, n - 3):
            for k in range(3, n - 3):
                grad[i, j, k, 0] = -(c1 * (phi[i + 1, j, k] - phi[i - 1, j, k])
                                     + c2 * (phi[i + 2, j, k] - phi[i - 2, j, k])
                                     + c3 * (phi[i + 3, j, k] - phi[i - 3, j, k]))
                grad[i, j, k, 1] = -(c1 * (phi[i, j + 1, k] - phi[i, j - 1, k])
                                     + c2 * (phi[i, j + 2, k] - phi[i, j - 2, k])
                                     + c3 * (phi[i, j + 3, k] - phi[i, j - 3, k]))
                grad[i, j, k, 2] = -(c1 * (phi[i, j, k + 1] - phi[i, j, k - 1])
                                     + c2 * (phi[i, j, k + 2] - phi[i, j, k - 2])
                                     + c3 * (phi[i, j, k + 3] - phi[i, j, k - 3]))


@njit(cache=True, parallel=True)
def _interpolate(pos, lo, inv_cell, phi, grad, acc, pot):
    """PCS interpolation of -grad phi and phi (mesh units) to the particles."""
    for p in prange(pos.shape[0]):
        wx = np.empty(4)
        wy = np.empty(4)
        wz = np.empty(4)
        i = _pcs((pos[p, 0] - lo[0]) * inv_cell - 0.5, wx)
        j = _pcs((pos[p, 1] - lo[1]) * inv_cell - 0.5, wy)
        k = _pcs((pos[p, 2] - lo[2]) * inv_cell - 0.5, wz)
        ax = 0.0
        ay = 0.0
        az = 0.0
        ph = 0.0
        for a in range(4):
            for b in range(4):
                wab = wx[a] * wy[b]
                for c in range(4):
                    w = wab * wz[c]
                    ax += w * grad[i + a, j + b, k + c, 0]
                    ay += w * grad[i + a, j + b, k + c, 1]
                    az += w * grad[i + a, j + b, k + c, 2]
                    ph += w * phi[i + a, j + b, k + c]
        acc[p, 0] = ax
        acc[p, 1] = ay
        acc[p, 2] = az
        pot[p] = ph


def green_function(n, smoothing=SMOOTHING):
    """The long-range kernel -erf(r / 2 r_s) / r (cell units, r_s = smoothing cells) sampled on
    the (2n)^3 padded mesh and transformed (real: the kernel is even), divided by the squared
    PCS window prod_k sinc^8(pi f_k / 2n) of assignment and interpolation. Shape (2n, 2n, n+1)."""
    m = 2 * n
    d = np.arange(m, dtype=np.float64)
    d = np.where(d < n, d, d - m)
    r = np.sqrt(d[:, None, None] ** 2 + d[None, :, None] ** 2 + d[None, None, :] ** 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = -erf(r / (2.0 * smoothing)) / r
    g[0, 0, 0] = -1.0 / (math.sqrt(math.pi) * smoothing)
    green = sfft.rfftn(g).real
    f = np.arange(m)
    s = np.sinc(np.minimum(f, m - f) / m)  # sin(pi f/2n)/(pi f/2n), f the signed frequency
    w = (s[:, None, None] * s[None, :, None] * s[None, None, :n + 1]) ** (2 * ORDER)
    return green / w


def _convolve(rho, green, workers):
    """Cyclic convolution of the n^3 mass mesh, zero-padded to (2n)^3, with the transformed kernel;
    the transforms skip the padding going in and compute only the n^3 cells coming out."""
    n = rho.shape[0]
    a = sfft.rfft(rho, n=2 * n, axis=2, workers=workers)
    a = sfft.fft(a, n=2 * n, axis=1, workers=workers)
    a = sfft.fft(a, n=2 * n, axis=0, workers=workers)
    a *= green
    a = sfft.ifft(a, axis=0, workers=workers)[:n]
    a = sfft.ifft(a, axis=1, workers=workers)[:, :n]
    return np.ascontiguousarray(sfft.irfft(a, n=2 * n, axis=2, workers=workers)[:, :, :n])


class MeshGravity:
    """Long-range accelerations and potentials of all particles on an n^3 mesh that is placed
    around them anew at every call (a cube with MARGIN empty cells on each side, so it follows
    an expanding or collapsing domain); ``r_s`` of the last call is the split scale that the
    short-range tree must use with it."""

    def __init__(self, n, smoothing=SMOOTHING, workers=1):
        if n < 2 * MARGIN + 2:
            raise ValueError(f"mesh of {n} cells: at least {2 * MARGIN + 2} needed")
        self.n = int(n)
        self.smoothing = smoothing
        self.workers = workers
        self.green = green_function(self.n, smoothing)
        self.r_s = None

    def field(self, pos, mass, G=1.0, ids=None):
        """(acc (N, 3), phi (N,)) of the long-range part; phi excludes each particle's own
        long-range self-potential -G m / (sqrt(pi) r_s). With ``ids`` the mass is assigned in
        the order of the particle IDs, so each particle's field does not depend on the order of
        the arrays, bit for bit (a run resumed from a snapshot, whose particles were re-sorted,
        gets the field of the run it continues)."""
        pos = np.ascontiguousarray(pos, np.float64)
        mass = np.ascontiguousarray(mass, np.float64)
        order = np.arange(pos.shape[0]) if ids is None else np.argsort(ids, kind="stable")
        lo = pos.min(axis=0)
        hi = pos.max(axis=0)
        extent = max(float((hi - lo).max()), 1e-300)
        cell = extent / (self.n - 2 * MARGIN) * (1.0 + 1e-9)
        corner = 0.5 * (lo + hi) - 0.5 * self.n * cell
        rho = np.empty((self.n, self.n, self.n))
        _assign(pos, mass, order, corner, 1.0 / cell, rho)
        phi_mesh = _convolve(rho, self.green, self.workers)
        grad = np.empty((self.n, self.n, self.n, 3))
        _gradient(phi_mesh, grad)
        acc = np.empty_like(pos)
        phi = np.empty(pos.shape[0])
        _interpolate(pos, corner, 1.0 / cell, phi_mesh, grad, acc, phi)
        self.r_s = self.smoothing * cell
        acc *= G / (cell * cell)
        phi *= G / cell
        phi += G * mass / (math.sqrt(math.pi) * self.r_s)
        return acc, phi
