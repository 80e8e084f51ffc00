"""SPH and SPMHD step cost in microseconds per particle per full step (every particle active), in
2D and 3D, on the numba threads given (default 2).

    python benchmarks/bench_sph.py [--threads 2] [--sizes 1e4 1e5 1e6] [--dims 2 3]

Per step: sort (Morton build of a shuffled input), refit, neighbour lists, density (h solve;
for MHD with the field gradients in its last pass), for MHD (scheme tp13_cleaned: every MHD
term on) the resistivity switch, then the force loop (hydro, and for MHD the MHD terms in the
same loop). "step" is lists + density + switch + forces, the cost the hydro/MHD comparison is
about. Particles: in 3D a relaxed 16^3 periodic glass tiled to
the size (cached in benchmarks/cache/), 58 neighbours at hfact 1.2; in 2D a hexagonal lattice
jittered by 5% of a spacing (about 18 neighbours). Random velocities and fields, so no loop is
short-cut by zeros.
"""
import argparse
import time
from pathlib import Path

import numba
import numpy as np

from solver.density import LIST_PAD, solve_density
from solver.forces import sph_forces
from solver.mhd import CLEAN_FAST, RESIST_ARTIFICIAL
from solver.setups.glass import relax
from solver.setups.lattice import hexagonal
from solver.state import Box, State
from solver.switches import TP13, update_resistivity_switch
from solver.tree import Tree

CACHE = Path(__file__).parent / "cache"
HFACT = 1.2


def glass_3d(n_target, n0=4096):
    CACHE.mkdir(exist_ok=True)
    f = CACHE / f"glass3d_{n0}.npy"
    if not f.exists():
        np.save(f, relax(n0, 3, steps=100, step_factor=0.5))
    g = np.load(f)
    k = max(1, int(round((n_target / len(g)) ** (1 / 3))))
    shifts = np.stack(np.meshgrid(*[np.arange(k)] * 3, indexing="ij"), -1).reshape(-1, 3)
    return (g[None, :, :] + shifts[:, None, :]).reshape(-1, 3) / k


def lattice_2d(n_target, rng):
    nx = int(round(np.sqrt(n_target / (2 / np.sqrt(3)))))
    pos = hexagonal(nx, [0.0, 0.0], [1.0, 1.0])
    pos[:, :2] = (pos[:, :2] + rng.normal(scale=0.05 / nx, size=(len(pos), 2))) % 1.0
    return pos


def make_state(ndim, n_target, rng):
    pos = glass_3d(n_target) if ndim == 3 else lattice_2d(n_target, rng)
    n = len(pos)
    box = Box.make(ndim, [0.0] * ndim, [1.0] * ndim, periodic=True)
    st = State.allocate(n, box, 5.0 / 3.0)
    st.pos[:] = pos
    st.mass[:] = 1.0 / n
    st.h[:] = HFACT * n ** (-1.0 / ndim)
    st.u[:] = 1.0
    st.alpha[:] = 1.0
    st.alpha_u[:] = 0.5
    st.vel[:, :ndim] = rng.normal(scale=0.1, size=(n, ndim))
    st.B[:] = 0.5 + rng.normal(scale=0.1, size=(n, 3))
    st.psi[:] = rng.normal(scale=0.01, size=n)
    return st


def bench(ndim, n_target, mhd, repeat=3, seed=0):
    rng = np.random.default_rng(seed)
    st = make_state(ndim, n_target, rng)
    n, box = st.n, st.box
    tree = Tree(ndim, box.lo, box.size, box.periodic)
    targets = np.arange(n)
    vsig, lap, gradb = np.empty(n), np.empty(n), np.empty(n)
    curl = np.empty((n, 3))
    best = {}

    def timed(name, fn):
        t0 = time.perf_counter()
        out = fn()
        best[name] = min(best.get(name, np.inf), time.perf_counter() - t0)
        return out

    for _ in range(repeat):
        st.reorder(rng.permutation(n))  # the sort starts from an unordered input every time
        radius = 2.0 * LIST_PAD * st.h
        order = timed("sort", lambda: tree.build(st.pos, radius))
        st.reorder(order)
        radius = radius[order]
        timed("refit", lambda: tree.refit(st.pos, radius))
        lists = timed("lists", lambda: tree.neighbours(targets, st.pos, radius))
        timed("density", lambda: solve_density(
            targets, *lists, st.pos, st.vel, st.mass, st.h, st.rho, st.omega, st.divv, radius,
            st.frozen, box.size, box.periodic, ndim, HFACT, 1e-6, mhd, st.B, st.divB, curl,
            gradb))
        if mhd:
            timed("switch", lambda: update_resistivity_switch(
                targets, np.full(n, 1e-4), st.h, st.rho, st.B, st.divB, curl, gradb, st.u,
                st.B, st.gamma, st.alpha_B, TP13, 1.0, True))
        timed("forces", lambda: sph_forces(
            targets, *lists, st.pos, st.vel, st.mass, st.u, st.h, st.rho, st.omega, st.alpha,
            st.alpha_u, st.B, st.psi, st.alpha_B, st.divB, st.divv, st.frozen, box.size,
            box.periodic, ndim, st.gamma, mhd, RESIST_ARTIFICIAL, 0.0, CLEAN_FAST, 1.0, True, 1.0,
            st.acc, st.dudt, vsig, lap, st.dBdt, st.dpsidt))
    us = {k: 1e6 * v / n for k, v in best.items()}
    us["step"] = sum(v for k, v in us.items() if k not in ("sort", "refit"))
    print(f"{ndim}D {'MHD  ' if mhd else 'hydro'} N = {n:8d}  list entries/particle = "
          f"{lists[1].mean():5.1f}  " + "  ".join(f"{k} {v:5.2f}" for k, v in us.items()),
          flush=True)
    return us["step"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e4, 1e5, 1e6])
    ap.add_argument("--dims", type=int, nargs="+", default=[2, 3])
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    print(f"threads = {numba.get_num_threads()}; microseconds per particle (best of 3)")
    for ndim in a.dims:
        bench(ndim, 1e4, True, repeat=1)  # compile
        for n in a.sizes:
            hydro = bench(ndim, n, False)
            mhd = bench(ndim, n, True)
            print(f"   MHD/hydro step cost = {mhd / hydro:.2f}")


if __name__ == "__main__":
    main()
