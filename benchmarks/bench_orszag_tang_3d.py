"""Cost of an SPMHD step on the 3D Orszag-Tang slab (setup orszag_tang, dimension 3, Phantom's
``orstang`` problem: 24 close-packed layers, 64 x 74 x 24 = 113,664 particles at 64 across),
through the integrator as a run uses it, on the numba threads given (default 2).

    python benchmarks/bench_orszag_tang_3d.py [--threads 2] [--resolutions 64 128]
        [--schemes tp13_cleaned ...] [--steps 8] [--block]

All-active steps: dt_max below the Courant step, so every particle is active on every one of
``--steps`` steps (after an untimed compile run). Prints microseconds of wall time per
particle-step (the best of 2 runs), the split by stage (sort and refit of the tree, neighbour
lists, density with its h solve, field gradients, resistivity switch, the force loop (hydro and MHD),
timesteps with the limiter, and the rest: kicks, drifts, viscosity switches, bookkeeping) and
the neighbour count (inside 2h) and list entries per particle.

``--block``: the block-timestep case. A cylinder through the slab at the centre is heated
(u x 256, so its steps are 16x shorter) to make a fraction of about 1% or 10% of the particles
active on most substeps; prints, over the substeps with fewer than half the particles active,
the mean active fraction and the wall time per active particle update, beside the all-active
figure of the same run.
"""
import argparse
import time

import numba
import numpy as np

from solver import density, integrate, tree
from solver.integrate import Simulation
from solver.setups import resolve

STAGES = {  # stage: (module, function name) wrapped by a timer
    "sort+refit": (Simulation, "_sort_or_refit"),
    "lists": (tree.Tree, "neighbours"),
    "density": (density, "solve_density"),
    "switch": (integrate, "update_resistivity_switch"),
    "forces": (integrate, "sph_forces"),
    "timesteps": (integrate, "new_steps"),
    "limiter": (integrate, "wake_neighbours"),
}


def timers():
    """Wrap each stage's function with an accumulating timer; returns the totals dict."""
    total = dict.fromkeys(STAGES, 0.0)
    for name, (owner, attr) in STAGES.items():
        fn = getattr(owner, attr)

        def wrapped(*args, _fn=fn, _name=name, **kw):
            t0 = time.perf_counter()
            out = _fn(*args, **kw)
            total[_name] += time.perf_counter() - t0
            return out
        setattr(owner, attr, wrapped)
    return total


def simulation(resolution, scheme, dt_max=None, hot_fraction=0.0):
    p, setup = resolve({"setup": "orszag_tang", "dimension": 3, "resolution": resolution,
                        "scheme": scheme, "dt_max": dt_max, "n_diagnostics": 1})
    st = setup.make_state(p)
    if hot_fraction:  # a cylinder of that share of the slab's area, along z at the centre
        r2 = (st.pos[:, 0] - 0.5) ** 2 + (st.pos[:, 1] - 0.5) ** 2
        st.u[r2 < hot_fraction / np.pi] *= 256.0
    sim = Simulation(st, p)
    sim.initialise()
    return sim


def all_active(resolution, scheme, steps, total):
    dt = 2e-4 * 64 / resolution  # below the Courant step h/v_sig ~ 2.5e-3 (64 across)
    sim = simulation(resolution, scheme, dt_max=dt)
    for k in total:
        total[k] = 0.0
    t0 = time.perf_counter()
    sim.advance_to(steps * dt)
    wall = time.perf_counter() - t0
    assert sim.n_updates == (steps + 1) * sim.state.n, "not every particle was active"
    s = sim.state
    r = np.sqrt(np.sum((s.pos[:200, None, :] - s.pos[None, :, :]) ** 2, axis=-1))  # 200 samples
    nb = np.mean(np.sum(r < 2.0 * s.h[:200, None], axis=1) - 1)
    lists = sim.tree.neighbours(np.arange(200), s.pos, sim.radius)[1].mean()
    us = {k: 1e6 * v / sim.n_updates for k, v in total.items()}
    us["rest"] = 1e6 * wall / sim.n_updates - sum(us.values())
    return 1e6 * wall / sim.n_updates, us, s.n, nb, lists


def block(resolution, scheme, hot_fraction):
    sim = simulation(resolution, scheme, hot_fraction=hot_fraction)
    stamps = []
    forces = sim.forces

    def recorded(ti_now):
        out = forces(ti_now)
        stamps.append((time.perf_counter(), out[0].shape[0]))
        return out
    sim.forces = recorded
    t_step = 4e-3 * 64 / resolution  # a few of the heated particles' steps
    sim.advance_to(t_step)
    t = np.array([x[0] for x in stamps])
    active = np.array([x[1] for x in stamps[1:]])  # the work between stamps k and k+1 is step k+1
    dt = np.diff(t)
    few = active < 0.5 * sim.state.n
    full = ~few
    per_few = 1e6 * dt[few].sum() / active[few].sum() if few.any() else np.nan
    per_full = 1e6 * dt[full].sum() / active[full].sum() if full.any() else np.nan
    return active[few].mean() / sim.state.n if few.any() else np.nan, per_few, per_full, few.sum()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--resolutions", type=int, nargs="+", default=[64, 128])
    ap.add_argument("--schemes", nargs="+", default=["tp13_cleaned"])
    ap.add_argument("--steps", type=int, default=8)
    ap.add_argument("--block", action="store_true")
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    total = timers()
    for scheme in a.schemes:
        all_active(16, scheme, 2, total)  # compile
    print(f"threads = {numba.get_num_threads()}; microseconds of wall time per particle-step, "
          f"best of 2, {a.steps} all-active steps")
    for scheme in a.schemes:
        for n in a.resolutions:
            best = None
            for _ in range(2):
                r = all_active(n, scheme, a.steps, total)
                best = r if best is None or r[0] < best[0] else best
            us, split, npart, nb, lists = best
            print(f"{scheme:13s} {n:4d} across N = {npart:7d}  neighbours {nb:5.1f}  list "
                  f"entries {lists:5.1f}  step {us:5.2f}  |  " +
                  "  ".join(f"{k} {v:4.2f}" for k, v in split.items()), flush=True)
            if a.block:
                for f in (0.01, 0.1):
                    frac, few, full, nsteps = block(n, scheme, f)
                    print(f"    block steps, cylinder {f:4.0%} of the area: {nsteps} substeps "
                          f"with {frac:5.1%} active on average: {few:5.2f} us per active "
                          f"particle, {few / us:4.1f}x the all-active step ({full:5.2f} on this "
                          "run's all-active steps)", flush=True)


if __name__ == "__main__":
    main()
