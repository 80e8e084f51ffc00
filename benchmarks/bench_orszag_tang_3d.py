"""Cost of an SPMHD step on the 3D Orszag-Tang slab (setup orszag_tang, dimension 3, Phantom's
``orstang`` problem: 24 close-packed layers, 64 x 74 x 24 = 113,664 particles at 64 across),
through the integrator as a run uses it, on the numba threads given (default 2).

    python benchmarks/bench_orszag_tang_3d.py [--threads 2] [--resolutions 64 128]
        [--schemes tp13_cleaned ...] [--steps 8] [--block]

All-active steps: dt_max below the Courant step, so every particle is active on every one of
``--steps`` steps (after an untimed compile run). Prints microseconds of wall time per
particle-step (the best of 2 runs), the split by stage (sort and refit of the tree, neighbour
lists, density with its h solve and the field gradients, resistivity switch, the force loop
(hydro and MHD), timesteps with the limiter, and the rest: kicks, drifts, viscosity switches,
bookkeeping) and the neighbour count (inside 2h) and list entries per particle.

``--block``: the block-timestep case. A cylinder through the slab at the centre is heated
(u x 256, so its steps are 16x shorter, and the limiter keeps its neighbours within 4x), and
every substep is timed over a few of the heated particles' steps; prints the wall time per
active particle update over the substeps with about 1% (0.5-2%) and 10% (5-20%) of the
particles active, and its ratio to the all-active step (every substep's whole work: sort or
refit, lists, prediction, forces, timesteps, kicks and the drift of every particle). Like the
all-active figure it is the best of repeated runs (3), with the spread of the repeats beside
it: a 1% substep lasts ~10 ms, so one slow moment of a shared machine moves a single run's
figure by tens of per cent.
"""
import argparse
import time

import numba
import numpy as np
from scipy.spatial import cKDTree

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
    sample = np.arange(0, s.n, 97)
    tree = cKDTree(s.pos, boxsize=s.box.size)
    nb = np.mean([len(tree.query_ball_point(s.pos[i], 2.0 * s.h[i])) - 1 for i in sample])
    lists = sim.tree.neighbours(sample, s.pos, sim.radius)[1].mean()
    us = {k: 1e6 * v / sim.n_updates for k, v in total.items()}
    us["rest"] = 1e6 * wall / sim.n_updates - sum(us.values())
    return 1e6 * wall / sim.n_updates, us, s.n, nb, lists


def block(resolution, scheme, hot_fraction):
    """(active particles, wall time) of each substep of a run with a heated cylinder, and N."""
    sim = simulation(resolution, scheme, hot_fraction=hot_fraction)
    stamps = []
    forces = sim.forces

    def recorded(ti_now):
        t0 = time.perf_counter()
        out = forces(ti_now)
        stamps.append((t0, out[0].shape[0]))
        return out
    sim.forces = recorded
    sim.advance_to(8e-3 * 64 / resolution)  # a few of the heated particles' steps
    t = np.array([x[0] for x in stamps])
    active = np.array([x[1] for x in stamps[:-1]])  # from one step's forces to the next's
    return active, np.diff(t), sim.state.n


def block_costs(resolution, scheme, repeats=3):
    """{case: (substeps, mean active fraction, wall us per active particle update: the best
    and the worst of the repeats)} over the substeps with about 1% (0.5-2%) and 10% (5-20%)
    of the particles active, from runs with heated cylinders of 0.05% and 2% of the area."""
    per_run = []
    for _ in range(repeats):
        runs = [block(resolution, scheme, f) for f in (5e-4, 0.02)]
        active = np.concatenate([r[0] for r in runs])
        dt = np.concatenate([r[1] for r in runs])
        n = runs[0][2]
        row = {}
        for name, lo, hi in (("1%", 0.005, 0.02), ("10%", 0.05, 0.2)):
            m = (active >= lo * n) & (active < hi * n)
            row[name] = (m.sum(), active[m].mean() / n if m.any() else np.nan,
                         1e6 * dt[m].sum() / active[m].sum() if m.any() else np.nan)
        per_run.append(row)
    return {name: (per_run[0][name][0], per_run[0][name][1],
                   min(r[name][2] for r in per_run), max(r[name][2] for r in per_run))
            for name in per_run[0]}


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
        all_active(16, scheme, 2, total)  # compile (or load from numba's cache)
        if a.block:
            block(32, scheme, 5e-3)  # and the functions only sparse steps call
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
                for case, (nsub, frac, per, worst) in block_costs(n, scheme).items():
                    print(f"    block steps, {case:>3s} active: {nsub:2d} substeps with "
                          f"{frac:5.1%} active on average, {per:5.2f} us per active particle "
                          f"update (repeats up to {worst:5.2f}), {per / us:4.2f}x the all-active "
                          "step", flush=True)


if __name__ == "__main__":
    main()
