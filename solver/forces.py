"""The SPH pair loop: hydro forces (hydro.hydro_pair) and, with a field, the MHD terms
(mhd.mhd_pair) of the active particles in one pass over their neighbour lists.

One loop for both, as the pair interactions of SWIFT's schemes are called from one loop: the
pair geometry, the kernel gradients F(r, h_i) and F(r, h_j), the velocity difference and the
two fast speeds along rhat are computed once per pair and shared (the viscosity's and the
resistivity's signal speeds are the same v_f). On the 3D Orszag-Tang slab the two loops, one
per physics, cost 2.4 + 3.4 us per particle-step and this one 3.2 (benchmarks/SPH.md). Per
target, 1/h_i, 1/rho_i and 1/(Omega_i rho_i) are taken once and a pair needs four divisions
(1/r, 1/h_j, 1/(Omega_j rho_j), 2/(rho_i + rho_j)); precomputing those of every particle was slower, the loop
being bound by the neighbours' loads.

Returns through the arrays: acc (set), dudt (set), vsig_max (max_j v_sig, at least
sqrt(c_i^2 + v_A,i^2)), lap_u, and with ``mhd`` dB/dt and dpsi/dt (set).
"""
import numpy as np
from numba import njit, prange

from .hydro import fast_speed, hydro_pair
from .kernels import kernel_f_hinv
from .mhd import CLEAN_FAST, mhd_pair
from .tree import CHUNK, min_image


@njit(cache=True, parallel=True, error_model="numpy")
def sph_forces(targets, offsets, counts, nbrs, pos, vel, mass, u, h, rho, omega, alpha, alpha_u,
               B, psi, alpha_B, divB, divv, frozen, size, periodic, ndim, gamma, mhd,
               resistivity, eta, cleaning, sigma, psi_divv, beta_borve, acc, dudt, vsig_max,
               lap_u, dBdt, dpsidt):
    nt = targets.shape[0]
    gm1 = gamma - 1.0
    for c in prange((nt + CHUNK - 1) // CHUNK):
        for t in range(c * CHUNK, min(nt, (c + 1) * CHUNK)):
            i = targets[t]
            c2i = gamma * gm1 * max(u[i], 0.0)
            bix, biy, biz = B[i, 0], B[i, 1], B[i, 2]
            b2i = bix * bix + biy * biy + biz * biz
            rhoi = rho[i]
            rhoi_inv = 1.0 / rhoi
            vmax = np.sqrt(c2i + b2i * rhoi_inv)
            if frozen[i]:
                acc[i, 0] = 0.0
                acc[i, 1] = 0.0
                acc[i, 2] = 0.0
                dudt[i] = 0.0
                vsig_max[i] = vmax
                lap_u[i] = 0.0
                if mhd:
                    dBdt[i, 0] = 0.0
                    dBdt[i, 1] = 0.0
                    dBdt[i, 2] = 0.0
                    dpsidt[i] = 0.0
                continue
            hi = h[i]
            hinv = 1.0 / hi
            oi = 1.0 / (omega[i] * rhoi)
            pi = gm1 * rhoi * u[i]
            pri = gm1 * u[i] * oi  # P_i/(Omega_i rho_i^2)
            xi, yi, zi = pos[i, 0], pos[i, 1], pos[i, 2]
            vxi, vyi, vzi = vel[i, 0], vel[i, 1], vel[i, 2]
            ax = 0.0
            ay = 0.0
            az = 0.0
            du = 0.0
            lap = 0.0
            borve = 0.0
            dbx = 0.0
            dby = 0.0
            dbz = 0.0
            for a in range(offsets[t], offsets[t] + counts[t]):
                j = nbrs[a]
                hj = h[j]
                dx = min_image(xi - pos[j, 0], size[0], periodic[0])
                dy = min_image(yi - pos[j, 1], size[1], periodic[1])
                dz = min_image(zi - pos[j, 2], size[2], periodic[2])
                r2 = dx * dx + dy * dy + dz * dz
                rmax = 2.0 * max(hi, hj)
                if r2 >= rmax * rmax or r2 == 0.0:
                    continue
                r = np.sqrt(r2)
                rinv = 1.0 / r
                ex = dx * rinv
                ey = dy * rinv
                ez = dz * rinv
                fi = kernel_f_hinv(r, hinv, ndim)
                fj = kernel_f_hinv(r, 1.0 / hj, ndim)
                mj = mass[j]
                rhoj = rho[j]
                oj = 1.0 / (omega[j] * rhoj)
                rhoj_inv = omega[j] * oj
                rhobar_inv = 2.0 / (rhoi + rhoj)
                dvx = vxi - vel[j, 0]
                dvy = vyi - vel[j, 1]
                dvz = vzi - vel[j, 2]
                w = dvx * ex + dvy * ey + dvz * ez
                bjx, bjy, bjz = B[j, 0], B[j, 1], B[j, 2]
                b2j = bjx * bjx + bjy * bjy + bjz * bjz
                bie = bix * ex + biy * ey + biz * ez
                bje = bjx * ex + bjy * ey + bjz * ez
                vfi = fast_speed(c2i, b2i, bie, rhoi_inv)
                vfj = fast_speed(gamma * gm1 * max(u[j], 0.0), b2j, bje, rhoj_inv)
                fp, dui, vsig, lp = hydro_pair(
                    mj, w, rinv, fi, fj, pri, gm1 * u[j] * oj, pi, gm1 * rhoj * u[j], u[i], u[j],
                    rhoj_inv, rhobar_inv, 0.5 * (alpha[i] + alpha[j]),
                    0.5 * (alpha_u[i] + alpha_u[j]), vfi, vfj)
                ax += fp * ex
                ay += fp * ey
                az += fp * ez
                du += dui
                lap += lp
                vmax = max(vmax, vsig)
                if mhd:
                    mx, my, mz, bo, bx, by, bz, dum = mhd_pair(
                        mj, ex, ey, ez, w, dvx, dvy, dvz, bix, biy, biz, bjx, bjy, bjz, b2i, b2j,
                        bie, bje, fi, fj, fi * oi * rhoi_inv, fj * oj * rhoj_inv, rhoi, oi,
                        rhobar_inv, rinv, vfi, vfj, 0.5 * (alpha_B[i] + alpha_B[j]),
                        resistivity, eta, cleaning, psi[i], psi[j])
                    ax += mx
                    ay += my
                    az += mz
                    borve += bo
                    dbx += bx
                    dby += by
                    dbz += bz
                    du += dum
            if mhd:
                ax -= beta_borve * bix * borve
                ay -= beta_borve * biy * borve
                az -= beta_borve * biz * borve
                dBdt[i, 0] = dbx
                dBdt[i, 1] = dby
                dBdt[i, 2] = dbz
                dpsidt[i] = 0.0
                if cleaning:  # mhd.py: CLEAN_FAST the local fast speed, CLEAN_SIGNAL max v_sig
                    vm = np.sqrt(c2i + b2i * rhoi_inv) if cleaning == CLEAN_FAST else vmax
                    dpsidt[i] = -vm * vm * divB[i] - sigma * vm * psi[i] * hinv
                    if psi_divv:
                        dpsidt[i] -= 0.5 * psi[i] * divv[i]
            acc[i, 0] = ax
            acc[i, 1] = ay
            acc[i, 2] = az
            dudt[i] = du
            vsig_max[i] = vmax
            lap_u[i] = lap
