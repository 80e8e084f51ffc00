"""SPH line-of-sight projections onto a square pixel map (as SPLASH, Price 2007, PASA 24, 159).

At the centre x_p of each pixel,

    I(x_p) = sum_j w_j F(|x_p - x_j|_perp, h_j),        w_j = (m_j / rho_j) A_j,

with F the column-integrated 3D M4 kernel of ``solver.kernels`` (support 2h),

    F(R, h) = int W3(sqrt(R^2 + z^2), h) dz = h^-2 Phi(R / h),
    Phi(q)  = (1/pi) int_{-sqrt(4 - q^2)}^{+sqrt(4 - q^2)} f(sqrt(q^2 + t^2)) dt,   0 <= q < 2,

normalised so that int F d^2R = 1 (2 pi int_0^2 Phi(q) q dq = 1). I is then the SPH estimate of
the column integral int A dl: in units of A x length (length the unit of ``pos``). For A = rho
it is the surface density, whose integral over the map is sum_j m_j when every kernel lies in it.

Phi is tabulated once (``column_kernel_table``: scipy.integrate.quad on ``N_TABLE`` points of q in
[0, 2], the break at q^2 + t^2 = 1 given to quad) and interpolated linearly inside numba.

* The caller multiplies the weights: ``weight = (m/rho) A`` (volume x A), one (N,) array or an
  (N, k) array of k fields projected in one pass. ``project`` knows nothing of units.
* ``axis`` names the image plane: 'xy' (line of sight z), 'xz' (line of sight y; image x across,
  z up), 'yz' (line of sight x; y across, z up).
* ``depth``: only particles whose centres lie within depth/2 of the centre along the line of
  sight are projected (the paper's maps have a depth of 2.9 Mpc); None projects every particle.
* Pixel sampling: F is sampled at pixel centres, accurate when h >= pixel size; the smoothing
  floor h -> max(h, h_min) (default h_min = one pixel, as render.py) keeps each kernel's
  integral where particles are smaller than pixels. Open (non-periodic) space only.
* Images are [ny, nx] (= [pixels, pixels]), the first image axis along the last array axis;
  pixel (i, j) is centred at (c0 - width/2 + (i + 1/2) dx, c1 - width/2 + (j + 1/2) dx).

The numba kernel loops over pixel rows in parallel: each particle is first listed under every
pixel row its kernel reaches (CSR lists), so the rows are independent and need no locks.
"""
import functools

import numpy as np
from numba import njit, prange
from scipy.integrate import quad

from ..kernels import SUPPORT, f_kernel

AXES = {"xy": (0, 1, 2), "xz": (0, 2, 1), "yz": (1, 2, 0)}  # (across, up, line of sight)
N_TABLE = 1001  # q = 0, 0.002, ..., 2


def _phi(q):
    """Phi(q) (module docstring) by quadrature."""
    if q >= SUPPORT:
        return 0.0
    tmax = np.sqrt(SUPPORT * SUPPORT - q * q)
    points = [np.sqrt(1.0 - q * q)] if q < 1.0 else None
    val, _ = quad(lambda t: f_kernel(np.sqrt(q * q + t * t)), 0.0, tmax, points=points,
                  epsabs=1e-13, epsrel=1e-12, limit=200)
    return 2.0 * val / np.pi


@functools.cache
def column_kernel_table(n=N_TABLE):
    """Phi at q = linspace(0, 2, n) (so F(R, h) = Phi(R/h) / h^2), computed at the first map
    (0.3 s of quadrature that every importer of this module would otherwise pay)."""
    q = np.linspace(0.0, SUPPORT, n)
    return np.array([_phi(x) for x in q])


DQ = SUPPORT / (N_TABLE - 1)


@njit(cache=True, inline="always")
def _phi_interp(q, table, dq):
    s = q / dq
    i = int(s)
    if i >= table.shape[0] - 1:
        return 0.0
    t = s - i
    return (1.0 - t) * table[i] + t * table[i + 1]


@njit(cache=True)
def _row_lists(u, v, h_eff, v0, dy, ny):
    """CSR lists: start[j]:start[j+1] index into part, the particles whose kernel reaches row j."""
    n = u.shape[0]
    count = np.zeros(ny, np.int64)
    lo = np.empty(n, np.int64)
    hi = np.empty(n, np.int64)
    for p in range(n):
        reach = SUPPORT * h_eff[p]
        lo[p] = max(0, int(np.floor((v[p] - reach - v0) / dy - 0.5)))
        hi[p] = min(ny - 1, int(np.ceil((v[p] + reach - v0) / dy - 0.5)))
        for j in range(lo[p], hi[p] + 1):
            count[j] += 1
    start = np.zeros(ny + 1, np.int64)
    for j in range(ny):
        start[j + 1] = start[j] + count[j]
    part = np.empty(start[ny], np.int64)
    cursor = start[:ny].copy()
    for p in range(n):
        for j in range(lo[p], hi[p] + 1):
            part[cursor[j]] = p
            cursor[j] += 1
    return start, part


@njit(cache=True, parallel=True)
def _project(u, v, h_eff, weight, u0, v0, dx, nx, ny, table, dq):
    """sum_j w_j F(|x_p - x_j|, h_j) at every pixel centre; weight is (N, nq)."""
    start, part = _row_lists(u, v, h_eff, v0, dx, ny)
    nq = weight.shape[1]
    img = np.zeros((nq, ny, nx))
    for j in prange(ny):
        yc = v0 + (j + 0.5) * dx
        for k in range(start[j], start[j + 1]):
            p = part[k]
            h = h_eff[p]
            reach = SUPPORT * h
            ddy = yc - v[p]
            if abs(ddy) >= reach:
                continue
            half = np.sqrt(reach * reach - ddy * ddy)
            i0 = max(0, int(np.floor((u[p] - half - u0) / dx - 0.5)))
            i1 = min(nx - 1, int(np.ceil((u[p] + half - u0) / dx - 0.5)))
            inv_h2 = 1.0 / (h * h)
            for i in range(i0, i1 + 1):
                ddx = u0 + (i + 0.5) * dx - u[p]
                r = np.sqrt(ddx * ddx + ddy * ddy)
                f = _phi_interp(r / h, table, dq) * inv_h2
                if f == 0.0:
                    continue
                for q in range(nq):
                    img[q, j, i] += f * weight[p, q]
    return img


def image_axes(axis):
    """(across, up, line of sight) coordinate indices of an image plane 'xy', 'xz' or 'yz'."""
    if axis not in AXES:
        raise ValueError(f"axis = {axis!r}: expected one of {sorted(AXES)} (the image plane)")
    return AXES[axis]


def project(pos, h, weight, centre, width, pixels, axis="xy", depth=None, h_min=None):
    """Column integral int A dl on a square map (see the module docstring).

    pos (N, 3), h (N,); weight (N,) or (N, k): (m_j / rho_j) A_j, already multiplied by the
    caller; centre (3,); width: the map's side (units of pos); pixels: pixels a side; axis: the
    image plane ('xy', 'xz', 'yz'); depth: the slab projected along the line of sight, centred
    on centre (None: everything); h_min: smoothing floor (default one pixel; 0 switches it off).

    Returns [pixels, pixels] (or [k, pixels, pixels]) in units of A x length.
    """
    a, b, c = image_axes(axis)
    pos = np.asarray(pos, float)
    centre = np.asarray(centre, float)
    w = np.asarray(weight, float)
    single = w.ndim == 1
    w = w.reshape(len(pos), -1)
    h = np.broadcast_to(np.asarray(h, float), (len(pos),))
    pixels, width = int(pixels), float(width)
    if pixels <= 0 or not width > 0:
        raise ValueError(f"bad map: width {width}, pixels {pixels}")
    dx = width / pixels
    sel = np.ones(len(pos), bool) if depth is None else \
        np.abs(pos[:, c] - centre[c]) <= 0.5 * float(depth)
    h_eff = np.maximum(h[sel], dx if h_min is None else float(h_min))
    img = _project(np.ascontiguousarray(pos[sel, a]), np.ascontiguousarray(pos[sel, b]), h_eff,
                   np.ascontiguousarray(w[sel]), centre[a] - 0.5 * width,
                   centre[b] - 0.5 * width, dx, pixels, pixels, column_kernel_table(), DQ)
    return img[0] if single else img


def pixel_centres(centre, width, pixels, axis="xy"):
    """(across (nx,), up (ny,)) pixel-centre coordinates of a ``project`` map."""
    a, b, _ = image_axes(axis)
    off = (np.arange(pixels) + 0.5) * width / pixels - 0.5 * width
    return centre[a] + off, centre[b] + off
