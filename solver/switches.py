"""Time-dependent dissipation switches, each integrated exactly over a step for frozen sources.

Artificial viscosity (Morris & Monaghan 1997 with the Rosswog & Price 2007 source):
    d alpha/dt = -(alpha - alpha_min)/tau + max(-div v, 0) (alpha_max - alpha),  tau = h/(C c),
    C = 0.2, alpha_min = 0.5 (the paper, sec. 2), alpha_max = 1; no Balsara factor (the paper
    does not mention one).
Artificial conductivity (Price 2008, JCP 227, 10040, eq. 30):
    d alpha_u/dt = -alpha_u/tau + h |lap u|/sqrt(u),  alpha_u in [0, 1], same tau.
Artificial resistivity, PM05 (Price & Monaghan 2005; alpha_B,min = 0, the paper sec. 2.1):
    d alpha_B/dt = -alpha_B/tau + max(|curl B|, |div B|)/sqrt(rho),  tau = h/(C v),
  v the sound speed c (``pm05_decay: sound``, the default) or the fast speed v_M (``fast``, as
  Price & Monaghan 2005 wrote it). The paper's code reuses the viscosity's h/(C c), and its
  Fig. 4 shows that it ran that: PM05's alpha_B "approaching unity at the shocks" of the
  low-beta blast (v_M/c = 8.5 outside the disc). Measured on the blast at t = 0.03 (PM05
  cleaned): with c, the largest alpha_B is 0.79 / 0.84 at 128 / 256 per row, with v_M 0.40 /
  0.48, and the 99th percentile 0.68 / 0.64 against 0.32 / 0.30; at the paper's 512 only c
  can come near 1. In the clusters (beta >> 1) the two barely differ.
TP13 (Tricco & Price 2013; the paper's eq. 1): alpha_B = h |grad B|/|B| (instantaneous),
both clipped to [0, alpha_B,max] (1 by default; 0.1 is the option the paper's sec. 4 mentions).
The ODE switches are linear in alpha for a frozen source, so alpha(t + dt) = alpha_eq +
(alpha - alpha_eq) exp(-k dt): stable for any dt.
"""
import numpy as np
from numba import njit, prange

DECAY_C = 0.2
PM05, TP13 = 2, 3  # schemes.RESISTIVITY_CODE


@njit(cache=True, parallel=True)
def update_switches(targets, dt, h, u, divv, lap_u, alpha, alpha_u, frozen, gamma, alpha_min,
                    alpha_max, conductivity):
    for t in prange(targets.shape[0]):
        i = targets[t]
        if frozen[i] or dt[t] <= 0.0:
            continue
        ui = max(u[i], 0.0)
        inv_tau = DECAY_C * np.sqrt(gamma * (gamma - 1.0) * ui) / h[i]
        s = max(-divv[i], 0.0)
        k = inv_tau + s
        if k > 0.0:
            eq = (alpha_min * inv_tau + s * alpha_max) / k
            alpha[i] = eq + (alpha[i] - eq) * np.exp(-k * dt[t])
        alpha[i] = min(max(alpha[i], alpha_min), alpha_max)
        if conductivity:
            su = h[i] * abs(lap_u[i]) / np.sqrt(ui) if ui > 0.0 else 0.0
            if inv_tau > 0.0:
                eq = su / inv_tau
                alpha_u[i] = eq + (alpha_u[i] - eq) * np.exp(-inv_tau * dt[t])
            else:
                alpha_u[i] += su * dt[t]
            alpha_u[i] = min(max(alpha_u[i], 0.0), 1.0)
        else:
            alpha_u[i] = 0.0


@njit(cache=True, parallel=True)
def update_resistivity_switch(targets, dt, h, rho, B, divB, curlB, gradB_norm, u, B_vm, gamma,
                              alpha_B, switch, alpha_B_max, decay_fast):
    """alpha_B of the targets. PM05's decay speed: the sound speed c (parameter pm05_decay), or
    if decay_fast v_M = sqrt(c^2 + |B_vm|^2/rho) (State.fast_speed's, taken here for the
    targets alone: at 1% active a fast speed of every particle was O(N) per step)."""
    for t in prange(targets.shape[0]):
        i = targets[t]
        b = np.sqrt(B[i, 0] ** 2 + B[i, 1] ** 2 + B[i, 2] ** 2)
        if switch == TP13:
            if gradB_norm[i] == 0.0:
                a = 0.0
            elif b == 0.0:
                a = alpha_B_max
            else:
                a = h[i] * gradB_norm[i] / b
        else:
            curl = np.sqrt(curlB[i, 0] ** 2 + curlB[i, 1] ** 2 + curlB[i, 2] ** 2)
            source = max(curl, abs(divB[i])) / np.sqrt(rho[i])
            vm2 = gamma * (gamma - 1.0) * max(u[i], 0.0)
            if decay_fast:
                vm2 += (B_vm[i, 0] ** 2 + B_vm[i, 1] ** 2 + B_vm[i, 2] ** 2) / rho[i]
            vm = np.sqrt(vm2)
            inv_tau = DECAY_C * vm / h[i]
            a = alpha_B[i]
            if inv_tau > 0.0:
                eq = source / inv_tau
                a = eq + (a - eq) * np.exp(-inv_tau * dt[t])
            else:
                a += source * dt[t]
        alpha_B[i] = min(max(a, 0.0), alpha_B_max)
