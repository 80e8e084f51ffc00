"""SPMHD: field gradients, the magnetic force, induction, resistivity and hyperbolic cleaning.

Units mu0 = 1 (magnetic pressure B^2/2). With G_i = grad_i W_ij(h_i)/Omega_i = rhat F_i/Omega_i
(kernels.py; notes/spmhd-methods.md sec. 0-6), for an active particle i:

Gradients (difference operator, h_i; the paper's eq. 2; computed in density.solve_density's last
pass, which visits the same pairs):
    (d_b B^a)_i = -1/(Omega_i rho_i) sum_j m_j (B_i - B_j)^a dW_ij(h_i)/dx^b,
    div B = trace, curl B from the antisymmetric part, |grad B| = Frobenius norm (eq. 3).
Force (conservative stress tensor S^ab = -B^2/2 delta^ab + B^a B^b; Price 2012 eq. 111) with the
Borve et al. (2001) correction, beta_hat = 1 at every plasma beta (the paper, sec. 2):
    dv_i/dt += sum_j m_j [S_i.G_i/rho_i^2 + S_j.G_j/rho_j^2] - beta_hat B_i (div B)^S_i/rho_i,
    (div B)^S_i = rho_i sum_j m_j [B_i.G_i/rho_i^2 + B_j.G_j/rho_j^2].
Induction (B form, GCD+ "Dolag version"): dB_i/dt = (B.grad)v - B div v
    = -1/(Omega_i rho_i) sum_j m_j [v_ij (B_i.grad_i W_ij) - B_i (v_ij.grad_i W_ij)] + D_i - (grad psi)^S_i.
Artificial resistivity (Price & Monaghan 2005; Price 2012 eq. 125) with alpha_ij = (alpha_B,i +
alpha_B,j)/2, v_sig,B = max((v_f,i + v_f,j)/2 - 3/2 v_ij.rhat, 0) (GCD+):
    D_i = rho_i sum_j m_j alpha_ij v_sig,B B_ij Fbar/rhobar^2,
    du_i/dt += -1/2 sum_j m_j alpha_ij v_sig,B |B_ij|^2 Fbar/rhobar^2  (the energy D removes).
Physical resistivity eta (cosmological "constant" scheme; ndspmhd), K = [F_i/(Omega_i rho_i^2) +
F_j/(Omega_j rho_j^2)]/r:  D_i = rho_i eta sum_j m_j B_ij K,  du_i/dt += -eta/2 sum_j m_j |B_ij|^2 K.
Hyperbolic cleaning (Tricco & Price 2012; the paper's eqs 4-7):
    (grad psi)^S_i = rho_i sum_j m_j [psi_i G_i/rho_i^2 + psi_j G_j/rho_j^2],
    dpsi_i/dt = -v_M^2 (div B)_i - sigma v_M psi_i/h_i - psi_i (div v)_i/2,
with the cleaning speed v_M (parameter ``cleaning_speed``, code CLEAN_FAST or CLEAN_SIGNAL):
``fast`` the local fast speed sqrt(c^2 + v_A^2) (Tricco & Price), ``signal`` the largest pair
signal speed of the particle, max_j v_sig,ij >= the fast speed (the Courant's, so the timestep
covers it): GCD+ takes v_M as the largest pair signal speed over its neighbours
(../shared/notes/spmhd-methods.md, sec. 6), faster cleaning where the flow converges.
The pair terms are ``mhd_pair``; the loop over pairs that calls it with the hydro terms is
forces.sph_forces. ``applied_resistivity`` is the eta the artificial term amounts to.
"""
import numpy as np
from numba import njit, prange

from .hydro import fast_speed
from .kernels import kernel_f_hinv
from .tree import min_image


RESIST_NONE, RESIST_ARTIFICIAL, RESIST_PHYSICAL = 0, 1, 2
CLEAN_NONE, CLEAN_FAST, CLEAN_SIGNAL = 0, 1, 2  # ``cleaning`` of mhd_pair and sph_forces


@njit(cache=True, error_model="numpy")
def mhd_pair(mj, ex, ey, ez, w, dvx, dvy, dvz, bix, biy, biz, bjx, bjy, bjz, b2i, b2j, bie, bje,
             fi, fj, gi, gj, rhoi, oi, rhobar_inv, rinv, vfi, vfj, alpha_B_ij, resistivity, eta,
             cleaning, psi_i, psi_j):
    """One neighbour's terms of the equations above, with gi = F_i/(Omega_i rho_i^2) and gj:
    returns (a_x, a_y, a_z, borve, dB_x, dB_y, dB_z, du): the stress-tensor force, the pair's
    term of (div B)^S_i/rho_i (the Borve correction is -beta_hat B_i times its sum), dB_i/dt
    (induction, resistivity, cleaning) and the resistive heating."""
    si = -0.5 * b2i * gi
    sj = -0.5 * b2j * gj
    ax = mj * ((bix * bie * gi + si * ex) + (bjx * bje * gj + sj * ex))
    ay = mj * ((biy * bie * gi + si * ey) + (bjy * bje * gj + sj * ey))
    az = mj * ((biz * bie * gi + si * ez) + (bjz * bje * gj + sj * ez))
    borve = mj * (bie * gi + bje * gj)
    f_ind = -mj * fi * oi  # oi = 1/(Omega_i rho_i)
    dbx = f_ind * (dvx * bie - bix * w)
    dby = f_ind * (dvy * bie - biy * w)
    dbz = f_ind * (dvz * bie - biz * w)
    du = 0.0
    if resistivity != RESIST_NONE:
        if resistivity == RESIST_ARTIFICIAL:
            vsig = max(0.5 * (vfi + vfj) - 1.5 * w, 0.0)
            q = mj * alpha_B_ij * vsig * 0.5 * (fi + fj) * rhobar_inv * rhobar_inv
        else:
            q = mj * eta * (gi + gj) * rinv
        ddx = bix - bjx
        ddy = biy - bjy
        ddz = biz - bjz
        dbx += rhoi * q * ddx
        dby += rhoi * q * ddy
        dbz += rhoi * q * ddz
        du -= 0.5 * q * (ddx * ddx + ddy * ddy + ddz * ddz)
    if cleaning:
        gp = rhoi * mj * (psi_i * gi + psi_j * gj)
        dbx -= gp * ex
        dby -= gp * ey
        dbz -= gp * ez
    return ax, ay, az, borve, dbx, dby, dbz, du


@njit(cache=True, parallel=True)
def applied_resistivity(targets, offsets, counts, nbrs, pos, vel, mass, h, rho, omega, u, B,
                        alpha_B, gamma, size, periodic, ndim):
    """The physical resistivity eta_i that the artificial term applies to each target.

    A pair's artificial term equals the physical-eta term above with
        eta_ij = alpha_ij v_sig,B (F_i + F_j)/2 / rhobar^2 |r_ij| / (g_i + g_j),
    g = F/(Omega rho^2): alpha_ij v_sig,B |r_ij|/2 at equal densities and Omega = 1, with the
    pair's own signal speed as the force takes it. Per particle, the mean over its pairs
    weighted by each pair's share of the diffusion of a smooth field,
    w_ij = m_j (g_i + g_j) |r_ij| (B_ij grows with |r_ij|). No smoothing-length convention
    enters: only the pair separation."""
    nt = targets.shape[0]
    out = np.zeros(nt)
    gm1 = gamma - 1.0
    for t in prange(nt):
        i = targets[t]
        hinv = 1.0 / h[i]
        c2i = gamma * gm1 * max(u[i], 0.0)
        b2i = B[i, 0] ** 2 + B[i, 1] ** 2 + B[i, 2] ** 2
        gi_fac = 1.0 / (omega[i] * rho[i] * rho[i])
        num = 0.0
        den = 0.0
        for a in range(offsets[t], offsets[t] + counts[t]):
            j = nbrs[a]
            dx = min_image(pos[i, 0] - pos[j, 0], size[0], periodic[0])
            dy = min_image(pos[i, 1] - pos[j, 1], size[1], periodic[1])
            dz = min_image(pos[i, 2] - pos[j, 2], size[2], periodic[2])
            r2 = dx * dx + dy * dy + dz * dz
            rmax = 2.0 * max(h[i], h[j])
            if r2 >= rmax * rmax or r2 == 0.0:
                continue
            r = np.sqrt(r2)
            ex, ey, ez = dx / r, dy / r, dz / r
            w = (vel[i, 0] - vel[j, 0]) * ex + (vel[i, 1] - vel[j, 1]) * ey \
                + (vel[i, 2] - vel[j, 2]) * ez
            bie = B[i, 0] * ex + B[i, 1] * ey + B[i, 2] * ez
            bje = B[j, 0] * ex + B[j, 1] * ey + B[j, 2] * ez
            b2j = B[j, 0] ** 2 + B[j, 1] ** 2 + B[j, 2] ** 2
            vfi = fast_speed(c2i, b2i, bie, 1.0 / rho[i])
            vfj = fast_speed(gamma * gm1 * max(u[j], 0.0), b2j, bje, 1.0 / rho[j])
            vsig = max(0.5 * (vfi + vfj) - 1.5 * w, 0.0)
            fi = -kernel_f_hinv(r, hinv, ndim)
            fj = -kernel_f_hinv(r, 1.0 / h[j], ndim)
            rhobar = 0.5 * (rho[i] + rho[j])
            g = fi * gi_fac + fj / (omega[j] * rho[j] * rho[j])
            wij = mass[j] * g * r
            num += mass[j] * 0.5 * (alpha_B[i] + alpha_B[j]) * vsig * 0.5 * (fi + fj) \
                / (rhobar * rhobar) * r * r
            den += wij
        out[t] = num / den if den > 0.0 else 0.0
    return out
