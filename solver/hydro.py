"""Hydrodynamic forces: the conservative grad-h equations with artificial viscosity and conductivity.

For an active particle i and its neighbours j (r_ij < 2 max(h_i, h_j)), with F = dW/dr (kernels.py),
F_i = F(r_ij, h_i), Fbar = (F_i + F_j)/2, rhobar = (rho_i + rho_j)/2, w = v_ij . rhat:
  dv_i/dt = -sum_j m_j [P_i/(Omega_i rho_i^2) F_i + P_j/(Omega_j rho_j^2) F_j] rhat
            + sum_{j, w<0} m_j alpha_ij v_sig w Fbar/rhobar rhat                    (viscosity)
  du_i/dt =  P_i/(Omega_i rho_i^2) sum_j m_j w F_i
            - 1/2 sum_{j, w<0} m_j alpha_ij v_sig w^2 Fbar/rhobar                   (viscous heating)
            + sum_j m_j alpha_u,ij v_u (u_i - u_j) Fbar/rhobar                      (conductivity)
(Price 2012, J. Comp. Phys. 231, 759, eqs 59, 64, 98-103; Monaghan 1997), with
  v_sig = (v_f,i + v_f,j)/2 - 3/2 w    (GCD+ convention, beta = 3),   v_u = sqrt(|P_i - P_j|/rhobar)
(Price 2008), where v_f is the fast magnetosonic speed along rhat (= c without a field):
  v_f^2 = [c^2 + v_A^2 + sqrt((c^2 + v_A^2)^2 - 4 c^2 (B.rhat)^2/rho)]/2,  v_A^2 = B^2/rho (mu0 = 1).
Also returned: max_j v_sig, at least sqrt(c_i^2 + v_A,i^2) (Courant condition; it bounds the
cleaning speed too), and lap u_i = 2 sum_j m_j/rho_j (u_i - u_j) Fbar/r (source of the conductivity
switch, switches.py).
The pair terms are ``hydro_pair``; the loop over pairs that calls it (and mhd.mhd_pair) is
forces.sph_forces.
"""
import numpy as np
from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def fast_speed(c2, b2, be, rho_inv):
    """Fast magnetosonic speed along a direction e, with b2 = |B|^2, be = B.e, rho_inv = 1/rho."""
    a2 = c2 + b2 * rho_inv
    return np.sqrt(0.5 * (a2 + np.sqrt(max(a2 * a2 - 4.0 * c2 * be * be * rho_inv, 0.0))))


@njit(cache=True, error_model="numpy")
def hydro_pair(mj, w, rinv, fi, fj, pri, prj, pi, pj, ui, uj, rhoj_inv, rhobar_inv, alpha_ij,
               alpha_u_ij, vfi, vfj):
    """One neighbour's terms of the equations above: (fp, du, vsig, lap) with dv_i/dt += fp rhat,
    du_i/dt += du, v_sig (for the Courant condition) and the term of lap u_i. pri = P_i/(Omega_i
    rho_i^2), alpha_ij and alpha_u_ij the pair means."""
    fbar = 0.5 * (fi + fj)
    fp = -mj * (pri * fi + prj * fj)
    du = pri * mj * w * fi
    vsig = 0.5 * (vfi + vfj)
    if w < 0.0:
        vsig -= 1.5 * w
        q = mj * alpha_ij * vsig * fbar * rhobar_inv
        fp += q * w
        du -= 0.5 * q * w * w
    du += mj * alpha_u_ij * np.sqrt(abs(pi - pj) * rhobar_inv) * (ui - uj) * fbar * rhobar_inv
    lap = 2.0 * mj * rhoj_inv * (ui - uj) * fbar * rinv
    return fp, du, vsig, lap
