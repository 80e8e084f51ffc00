"""The M4 cubic-spline kernel in 1, 2 and 3 dimensions (Monaghan & Lattanzio 1985).

W(r, h) = sigma_d h^-d f(q), q = r/h, support 2h (Monaghan's h), with
    f(q) = 1 - 3/2 q^2 + 3/4 q^3   (0 <= q < 1),   1/4 (2 - q)^3   (1 <= q < 2),
    sigma_d = 2/3, 10/(7 pi), 1/pi  in d = 1, 2, 3.
F(r, h) = dW/dr = sigma_d h^-(d+1) f'(q), so grad_i W_ij = rhat_ij F;
dW/dh = -sigma_d h^-(d+1) [d f(q) + q f'(q)].
h = hfact (m/rho)^(1/d) with hfact = 1.2 gives (4 pi/3)(2 hfact)^3 = 57.9 neighbours in 3D.
"""
import numpy as np
from numba import njit

SIGMA = np.array([0.0, 2.0 / 3.0, 10.0 / (7.0 * np.pi), 1.0 / np.pi])
SUPPORT = 2.0  # kernel radius in units of h


@njit(cache=True, inline="always")
def sigma_d(ndim):
    if ndim == 1:
        return 2.0 / 3.0
    if ndim == 2:
        return 10.0 / (7.0 * np.pi)
    return 1.0 / np.pi


@njit(cache=True, inline="always")
def f_kernel(q):
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * t * t * t
    return 0.0


@njit(cache=True, inline="always")
def df_kernel(q):
    if q < 1.0:
        return q * (-3.0 + 2.25 * q)
    if q < 2.0:
        t = 2.0 - q
        return -0.75 * t * t
    return 0.0


@njit(cache=True, inline="always")
def hpow(h, ndim):
    """h^ndim without a general pow."""
    if ndim == 1:
        return h
    if ndim == 2:
        return h * h
    return h * h * h


@njit(cache=True, inline="always")
def kernel_w(r, h, ndim):
    """W(r, h)."""
    return sigma_d(ndim) / hpow(h, ndim) * f_kernel(r / h)


@njit(cache=True, inline="always")
def kernel_f(r, h, ndim):
    """F(r, h) = dW/dr (<= 0); grad_i W_ij = rhat_ij F."""
    return kernel_f_hinv(r, 1.0 / h, ndim)


@njit(cache=True, inline="always")
def kernel_f_hinv(r, hinv, ndim):
    """F(r, h) from 1/h: the pair loops take 1/h_i once per particle and no division per pair."""
    return sigma_d(ndim) * hpow(hinv, ndim) * hinv * df_kernel(r * hinv)


@njit(cache=True, inline="always")
def dwdh_shape(q, ndim):
    """d f(q) + q f'(q): dW/dh = -sigma_d h^-(d+1) dwdh_shape(q)."""
    return ndim * f_kernel(q) + q * df_kernel(q)


@njit(cache=True, inline="always")
def kernel_dwdh(r, h, ndim):
    """dW/dh at fixed r."""
    return -sigma_d(ndim) / (hpow(h, ndim) * h) * dwdh_shape(r / h, ndim)


def expected_neighbours(hfact, ndim):
    """Mean number of neighbours inside 2h for h = hfact (m/rho)^(1/d)."""
    x = 2.0 * hfact
    return {1: 2.0 * x, 2: np.pi * x * x, 3: 4.0 / 3.0 * np.pi * x ** 3}[ndim]
