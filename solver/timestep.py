"""Individual power-of-two block timesteps on an integer timeline (GADGET-2 style).

Each synchronisation interval [t0, t1] (between outputs) is divided into 2^TICK_BITS ticks; a
particle's step is a power of two in ticks and starts on a multiple of itself, so every particle is
synchronised at t1. Criteria (Phantom's constants, Price et al. 2018, eqs 71-73):
    dt_C = C_cour h / v_sig,max   (C_cour = 0.3),    dt_f = C_force sqrt(h/|a|)   (C_force = 0.25),
and with self-gravity dt_g = sqrt(2 eta eps / |a|) (GADGET-2, Springel 2005 eq. 34; eta = 0.025),
the only criterion of dark matter (h = 0). With hyperbolic cleaning, the damping term
dpsi/dt = -sigma v_M psi/h (paper eq. 6) is stable in this kick-drift-kick only for
x = sigma v_M dt/h < 1: the closing half kick takes the rate at the predicted psi(1 - x), the
next opening half kick reuses it, and the map of (psi, dt dpsi/dt) per step,
[[1 - x/2, (1 - x)/2], [-x, -x]], has trace 1 - 3x/2 and determinant -x/2, so an eigenvalue
leaves the unit circle at x = 1. The Courant step gives x <= C_cour sigma (v_M <= v_sig), 1.5 at
sigma = 5, where the Orszag-Tang vortex's total energy grew 14-fold; so the step is also at most
    dt_psi = C_psi h / (sigma v_sig)   (C_psi = 0.5, half the bound, as v_sig may grow within a
step), which shortens the Courant step only for sigma > C_psi / C_cour = 1.67 (benchmarks/SPH.md,
"The damping term's stability").
Saitoh & Makino (2009) limiter: a particle's step is at most 4x the smallest step among its
neighbours; an inactive neighbour whose step is more than 4x an active particle's new step is woken:
its current step is cut to end at the active particle's next step, and the half kick it received at
the start of its step is corrected to the shortened step (Durier & Dalla Vecchia 2012).
"""
import numpy as np
from numba import njit, prange

from .kernels import hpow

TICK_BITS = 50
LIMITER = 4
C_PSI = 0.5  # cleaning's damping: sigma v_M dt/h <= C_PSI (stable below 1)


def courant_factor(courant, cleaning, sigma):
    """The factor C of the signal-speed step dt = C h / v_sig: C_cour, or with cleaning at most
    C_PSI / sigma (the damping term's stability, above)."""
    return min(courant, C_PSI / sigma) if cleaning else courant


@njit(cache=True, inline="always")
def _floor_pow2(x):
    s = np.int64(1)
    while s * 2 <= x:
        s *= 2
    return s


@njit(cache=True, parallel=True)
def new_steps(targets, offsets, counts, nbrs, slot, h, vsig, acc, acc_long, soft, ti_step, ti_now,
              dt_tick, max_ticks, courant, force_c, eta_grav):
    """New steps (ticks) of the active particles; slot[j] = index of j in targets or -1; |a| is
    that of acc + acc_long (TreePM's long-range part, zero without it).

    Returns 0 for a particle whose step would be shorter than one tick."""
    nt = targets.shape[0]
    raw = np.empty(nt, np.int64)
    for t in prange(nt):
        i = targets[t]
        dt = courant * h[i] / vsig[i] if vsig[i] > 0.0 else np.inf
        a = np.sqrt((acc[i, 0] + acc_long[i, 0]) ** 2 + (acc[i, 1] + acc_long[i, 1]) ** 2
                    + (acc[i, 2] + acc_long[i, 2]) ** 2)
        if a > 0.0 and h[i] > 0.0:
            dt = min(dt, force_c * np.sqrt(h[i] / a))
        if a > 0.0 and eta_grav > 0.0:
            dt = min(dt, np.sqrt(2.0 * eta_grav * soft[i] / a))
        x = dt / dt_tick
        raw[t] = max_ticks if x >= max_ticks else np.int64(x)
    steps = np.empty(nt, np.int64)
    for t in prange(nt):
        s = raw[t]
        for a in range(offsets[t], offsets[t] + counts[t]):
            j = nbrs[a]
            sj = raw[slot[j]] if slot[j] >= 0 else ti_step[j]
            if sj > 0:
                s = min(s, LIMITER * sj)
        if s < 1:
            steps[t] = 0
            continue
        s = _floor_pow2(s)
        while ti_now % s != 0:
            s //= 2
        steps[t] = s
    return steps


@njit(cache=True)
def wake_neighbours(targets, offsets, counts, nbrs, slot, steps, ti_now, ti_begin, ti_step, vel,
                    u, B, psi, acc, dudt, dBdt, dpsidt, dt_tick, wake_end):
    """Saitoh-Makino wake-up of inactive neighbours; returns how many were woken. wake_end is
    scratch of length N, all -1 before and after the call."""
    candidates = np.empty(counts.sum(), np.int64)  # the neighbours woken, each once
    nc = 0
    for t in range(targets.shape[0]):
        s = steps[t]
        for a in range(offsets[t], offsets[t] + counts[t]):
            j = nbrs[a]
            if slot[j] >= 0 or ti_step[j] <= LIMITER * s:
                continue
            e = ti_now + s
            if e < ti_begin[j] + ti_step[j] and (wake_end[j] < 0 or e < wake_end[j]):
                if wake_end[j] < 0:
                    candidates[nc] = j
                    nc += 1
                wake_end[j] = e
    woken = 0
    for j in candidates[:nc]:
        new = wake_end[j] - ti_begin[j]
        corr = 0.5 * (new - ti_step[j]) * dt_tick
        for k in range(3):
            vel[j, k] += acc[j, k] * corr
            B[j, k] += dBdt[j, k] * corr
        u[j] += dudt[j] * corr
        psi[j] += dpsidt[j] * corr
        ti_step[j] = new
        wake_end[j] = -1
        woken += 1
    return woken


@njit(cache=True, parallel=True)
def kick(targets, dt_old, dt_new, vel, vel_pred, u, u_pred, B, B_pred, psi, psi_pred, acc, dudt,
         dBdt, dpsidt, frozen):
    """Closing half kick of the step just ended and opening half kick of the next one, for the
    evolved fields (v, u, B, psi); the *_pred arrays get the values at the kick time."""
    for t in prange(targets.shape[0]):
        i = targets[t]
        if frozen[i]:
            continue
        h_old = 0.5 * dt_old[t]
        h_new = 0.5 * dt_new[t]
        for k in range(3):
            vel[i, k] += h_old * acc[i, k]
            vel_pred[i, k] = vel[i, k]
            vel[i, k] += h_new * acc[i, k]
            B[i, k] += h_old * dBdt[i, k]
            B_pred[i, k] = B[i, k]
            B[i, k] += h_new * dBdt[i, k]
        u[i] = max(u[i] + h_old * dudt[i], 0.0)
        u_pred[i] = u[i]
        u[i] = max(u[i] + h_new * dudt[i], 0.0)
        psi[i] += h_old * dpsidt[i]
        psi_pred[i] = psi[i]
        psi[i] += h_new * dpsidt[i]


@njit(cache=True, parallel=True)
def drift(dt, pos, vel, rho, h, divv, frozen, ndim, expansion=1.0, hubble=0.0, hubble_end=0.0,
          shift=-1.0):
    """Drift every particle by dt (only along the ndim used axes: in 1D/2D v_y, v_z stay physical
    components of a plane-symmetric flow), with h from the continuity equation,
    d ln h/dt = (div v)/d, and rho h^d kept fixed, as rho = m (hfact/h)^d has it (one exp per
    particle: the exp was most of the drift's cost). The other fields are predicted on demand
    (predict).

    Cosmological runs (expansion = a_end/a, hubble = H, hubble_end = H_end, shift =
    a_end a int dt/a^2) move the Hubble flow exactly: the peculiar velocity w = v - H r keeps
    p = a w (no peculiar force acts in a drift) and x = r/a moves by p int dt/a^2, so
        r_end = expansion r + shift w,   v_end = H_end r_end + w / expansion,
    and h grows with a, times the continuity equation's peculiar part, div v - d H. The
    defaults (shift < 0: dt) give the plain drift r += v dt."""
    if shift < 0.0:
        shift = dt
    decay = 1.0 / expansion
    for i in prange(pos.shape[0]):
        if frozen[i]:
            for k in range(ndim):
                pos[i, k] += vel[i, k] * dt
            continue
        for k in range(ndim):
            w = vel[i, k] - hubble * pos[i, k]
            pos[i, k] = expansion * pos[i, k] + shift * w
            vel[i, k] = hubble_end * pos[i, k] + decay * w
        f = expansion * np.exp((divv[i] - ndim * hubble) * dt / ndim)
        h[i] *= f
        rho[i] /= hpow(f, ndim)


@njit(cache=True)
def due(ti_begin, ti_step, ti_now):
    """Indices of the particles whose step ends at ti_now (the active ones), in order."""
    out = np.empty(ti_begin.shape[0], np.int64)
    n = 0
    for i in range(ti_begin.shape[0]):
        if ti_begin[i] + ti_step[i] == ti_now:
            out[n] = i
            n += 1
    return out[:n]


@njit(cache=True, parallel=True)
def next_end(ti_begin, ti_step):
    """The earliest end of a step, min(ti_begin + ti_step)."""
    m = ti_begin[0] + ti_step[0]
    for i in prange(ti_begin.shape[0]):
        m = min(m, ti_begin[i] + ti_step[i])
    return m


@njit(cache=True)
def members(targets, offsets, counts, nbrs, seen):
    """The targets and the particles of their neighbour lists, each once; seen is scratch of
    length N, all False before and after the call."""
    out = np.empty(targets.shape[0] + counts.sum(), np.int64)
    n = 0
    for t in range(targets.shape[0]):
        for a in range(offsets[t] - 1, offsets[t] + counts[t]):
            j = targets[t] if a < offsets[t] else nbrs[a]
            out[n] = j  # kept (n advances) only if not seen before
            n += not seen[j]
            seen[j] = True
    out = out[:n]
    seen[out] = False
    return out


@njit(cache=True, parallel=True)
def predict(idx, ti_now, dt_tick, vel, vel_pred, acc, u, u_pred, dudt, B, B_pred, dBdt, psi,
            psi_pred, dpsidt, ti_begin, ti_step):
    """v, u, B and psi of the particles idx predicted at ti_now. After the opening half kick x
    holds x(t_begin) + (dx/dt) dt/2, so
        x_pred = x + (dx/dt) (ti_now - ti_begin - ti_step/2) dt_tick.
    Only the particles whose pairs are summed need it (SWIFT's drift on demand): at 1% active,
    the drift that predicted all N took as long as the targets' forces (benchmarks/SPH.md)."""
    for t in prange(idx.shape[0]):
        i = idx[t]
        tp = (ti_now - ti_begin[i] - 0.5 * ti_step[i]) * dt_tick
        for k in range(3):
            vel_pred[i, k] = vel[i, k] + acc[i, k] * tp
            B_pred[i, k] = B[i, k] + dBdt[i, k] * tp
        u_pred[i] = max(u[i] + dudt[i] * tp, 0.0)
        psi_pred[i] = psi[i] + dpsidt[i] * tp
