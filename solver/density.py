"""Density and smoothing length (grad-h SPH; Springel & Hernquist 2002, Price 2012 sec. 2.4).

rho_i = sum_j m_j W(r_ij, h_i) (self included) together with h_i = hfact (m_i/rho_i)^(1/d), solved per
particle by Newton-Raphson on f(h) = sum_j m_j W(r_ij, h) - m_i (hfact/h)^d, falling back to bisection
when a Newton step leaves the bracket. Then rho_i = m_i (hfact/h_i)^d exactly and
    Omega_i = 1 + h_i/(d rho_i) sum_j m_j dW_ij(h_i)/dh,
    (div v)_i = -1/(Omega_i rho_i) sum_j m_j v_ij . grad_i W_ij(h_i)    (difference operator).
With ``gradients``, the last pass over the neighbours (at the converged h_i) also gives the
field gradients of mhd.py's docstring (the paper's eqs 2-3: div B, curl B, |grad B|), which use
the same pairs, h_i and 1/(Omega_i rho_i): one loop instead of two.
The sums run over the particle's neighbour list (radius R_i); a particle whose h would need a
larger list is flagged and redone by the caller.
"""
import numpy as np
from numba import njit, prange

from .kernels import df_kernel, dwdh_shape, f_kernel, hpow, sigma_d
from .tree import CHUNK, min_image

MAX_ITER = 60
LIST_PAD = 1.1  # lists reach 2 h LIST_PAD, so h may grow 10% before a list is rebuilt


@njit(cache=True, parallel=True, error_model="numpy")
def solve_density(targets, offsets, counts, nbrs, pos, vel, mass, h, rho, omega, divv, radius,
                  frozen, size, periodic, ndim, hfact, tol, gradients, B, divB, curlB, gradB_norm):
    nt = targets.shape[0]
    flagged = np.zeros(nt, np.bool_)
    nchunk = (nt + CHUNK - 1) // CHUNK
    for c in prange(nchunk):
        t0 = c * CHUNK
        t1 = min(nt, t0 + CHUNK)
        nmax = 1
        for t in range(t0, t1):
            nmax = max(nmax, counts[t])
        r = np.empty(nmax)
        g = np.empty((3, 3))
        d = np.empty(3)
        for t in range(t0, t1):
            i = targets[t]
            if frozen[i] and not gradients:
                continue
            nb = nbrs[offsets[t]:offsets[t] + counts[t]]
            for a in range(nb.shape[0]):
                j = nb[a]
                r2 = 0.0
                for k in range(3):
                    dx = min_image(pos[i, k] - pos[j, k], size[k], periodic[k])
                    r2 += dx * dx
                r[a] = np.sqrt(r2)
            mi = mass[i]
            hmax = 0.5 * radius[i]
            hi = h[i] if frozen[i] else min(h[i], hmax)
            h_lo = 0.0
            h_hi = np.inf
            ok = bool(frozen[i])  # a frozen particle keeps its h, rho and Omega
            for it in range(0 if ok else MAX_ITER):
                hinv = 1.0 / hi
                s0 = mi  # sum_j m_j f(q_j), self included: rho = sigma h^-d s0
                s1 = ndim * mi  # sum_j m_j (d f + q f'): d rho/dh = -sigma h^-(d+1) s1
                for a in range(nb.shape[0]):
                    q = r[a] * hinv
                    if q < 2.0:
                        mj = mass[nb[a]]
                        s0 += mj * f_kernel(q)
                        s1 += mj * dwdh_shape(q, ndim)
                rs = sigma_d(ndim) * hpow(hinv, ndim) * s0
                drs = -sigma_d(ndim) * hpow(hinv, ndim) * hinv * s1
                rh = mi * hpow(hfact / hi, ndim)
                f = rs - rh
                df = drs + ndim * rh / hi
                if f < 0.0:
                    h_lo = hi
                else:
                    h_hi = hi
                hn = hi - f / df if df > 0.0 else 2.0 * hi
                if not (hn > h_lo and hn < h_hi):
                    hn = 0.5 * (h_lo + h_hi) if h_hi < np.inf else 2.0 * hi
                if abs(hn - hi) < tol * hi:
                    hi = hn
                    ok = True
                    break
                if hn > hmax:
                    if hi >= hmax:
                        break
                    hn = hmax
                hi = hn
            if not ok or hi > hmax:
                flagged[t] = True
                h[i] = min(2.0 * h[i], 2.0 * hi)
                continue
            rhoi = mi * hpow(hfact / hi, ndim)
            hinv = 1.0 / hi
            s1 = ndim * mi
            dv = 0.0  # sum_j m_j v_ij.x_ij f'(q)/r, and g[k, l] the same with B_ij^k x^l
            g[:] = 0.0
            for a in range(nb.shape[0]):
                q = r[a] * hinv
                if q < 2.0 and r[a] > 0.0:
                    j = nb[a]
                    dfq = df_kernel(q)
                    s1 += mass[j] * dwdh_shape(q, ndim)
                    vr = 0.0
                    for k in range(3):
                        d[k] = min_image(pos[i, k] - pos[j, k], size[k], periodic[k])
                        vr += (vel[i, k] - vel[j, k]) * d[k]
                    f = mass[j] * dfq / r[a]
                    dv += vr * f
                    if gradients:
                        for k in range(3):
                            db = B[i, k] - B[j, k]
                            for l in range(3):
                                g[k, l] += db * d[l] * f
            fscale = sigma_d(ndim) * hpow(hinv, ndim) * hinv  # F = fscale f'(q), dW/dh too
            dv *= fscale
            if frozen[i]:
                rhoi = rho[i]
                om = omega[i]
            else:
                om = 1.0 - hi / (ndim * rhoi) * fscale * s1
                h[i] = hi
                rho[i] = rhoi
                omega[i] = om
                divv[i] = -dv / (om * rhoi)
            if gradients:  # d_l B_k = -1/(Omega rho) sum_j m_j (B_i - B_j)_k F_ij dx_l / r
                g *= -fscale / (om * rhoi)
                divB[i] = g[0, 0] + g[1, 1] + g[2, 2]
                curlB[i, 0] = g[2, 1] - g[1, 2]
                curlB[i, 1] = g[0, 2] - g[2, 0]
                curlB[i, 2] = g[1, 0] - g[0, 1]
                gradB_norm[i] = np.sqrt(np.sum(g * g))
    return flagged


def density_pass(tree, st, targets, radius, hfact, tol, curlB=None, gradB_norm=None,
                 predict=None, max_tries=20):
    """Neighbour lists of ``targets`` and their converged h, rho, Omega and div v; given curlB
    and gradB_norm arrays (n_gas), also div B (st.divB), curl B and |grad B| of B_pred.

    ``radius`` (the list radii the tree was refitted with) is widened where h outgrew it.
    ``predict(lists)``, if given, brings vel_pred and B_pred of the targets and their list
    neighbours up to date before the sums read them."""
    box = st.box
    gradients = curlB is not None
    if not gradients:
        curlB, gradB_norm = np.empty((0, 3)), np.empty(0)
    for _ in range(max_tries):
        lists = tree.neighbours(targets, st.pos, radius)
        if predict is not None:
            predict(lists)
        flagged = solve_density(targets, *lists, st.pos, st.vel_pred, st.mass, st.h, st.rho,
                                st.omega, st.divv, radius, st.frozen, box.size, box.periodic,
                                box.ndim, hfact, tol, gradients, st.B_pred, st.divB, curlB,
                                gradB_norm)
        if not flagged.any():
            return lists
        radius[targets] = 2.0 * LIST_PAD * st.h[targets]
        tree.refit(st.pos, radius)
    raise RuntimeError("smoothing lengths did not converge: the neighbour lists kept growing")
