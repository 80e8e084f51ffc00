"""Gravity's accuracy and cost, per setting: the radial bias on the homogeneous sphere of
cosmological initial conditions, rms force errors on clustered matter and on the laptop zoom,
all against direct summation, and the walk's cost in microseconds per target with all, 10% and 1%
of the particles active (the block-timestep case), on the numba threads given (default 2).

    python benchmarks/bench_gravity.py [--threads 2] [--plummer 2e4 1e5] [--zoom]

Settings: the tree alone with the geometric criterion (theta 0.7, the scales' setting before
TreePM) and with the relative one (the default alpha, and alpha 1e-4, which is what the tree
alone needs on homogeneous matter), and TreePM at the defaults (mesh 64, relative alpha): in
brackets its mesh time per call. Cases:
  sphere N     the zeldovich setup's uniform sphere at z = 60 (16^3 and 32^3 lattices): bias =
               mean (a - a_direct).r / a_direct.r over the inner half (the test's bound: 1e-4)
  plummer N    the two-species Plummer sphere of tests/test_gravity.py (clustered matter)
  zoom z=60/0  --zoom: the laptop DM-only zoom check run's initial conditions and its z = 0
               snapshot (the chosen candidate's, results/laptop/ics/candidate_k/; make them
               with snakemake first), errors of its finest particles
The targets of the 10% and 1% cases are random (of the finest, in the zoom); the zoom also has
those of the shortest gravitational steps (10%dt, 1%dt: the block-timestep active sets, which
are clustered); their a_old is the first pass's. Tables of
measured figures: benchmarks/GRAVITY.md.
"""
import argparse
import json
import time
from pathlib import Path

import h5py
import numba
import numpy as np

from solver.gravity import ALPHA, GravityTree, direct_summation, gravity_timestep
from solver.pm import MeshGravity
from solver.setups import resolve
from solver.units import COSMO

SETTINGS = {  # name: (pm_mesh, criterion, parameter)
    "tree theta 0.7": (0, "geometric", 0.7),
    f"tree alpha {ALPHA:g}": (0, "relative", ALPHA),
    "tree alpha 1e-4": (0, "relative", 1e-4),
    "TreePM": (64, "relative", ALPHA),
}
N_SAMPLE = 1500  # targets checked against direct summation


def best_of(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def evaluate(pos, mass, eps, G, setting):
    """(field(targets), mesh seconds): the setting's forces of any targets, with a_old of a
    first full pass, as in a run."""
    n_mesh, criterion, value = setting
    acc_long, split, t_mesh = 0.0, 0.0, 0.0
    if n_mesh:
        mesh = MeshGravity(n_mesh, workers=numba.get_num_threads())
        (acc_long, _), t_mesh = best_of(lambda: mesh.field(pos, mass, G))
        split = mesh.r_s
    tree = GravityTree()
    tree.build(pos, mass, eps)
    if criterion == "geometric":
        def field(targets):
            return tree.field(targets, value, G=G, split=split)[0] + _at(acc_long, targets)
        return field, t_mesh
    a_old = tree.field(G=G, split=split)[0] + acc_long

    def field(targets):
        targets = np.arange(len(pos)) if targets is None else targets
        return tree.field(targets, G=G, a_old=a_old[targets], alpha=value,
                          split=split)[0] + _at(acc_long, targets)
    return field, t_mesh


def _at(a, targets):
    return a[targets] if isinstance(a, np.ndarray) else a


def report(name, pos, mass, eps, G, check, measure=None, bias=False, stepped=False):
    """One line per setting: the error on the ``check`` targets and the cost; with ``stepped``
    also of the 10% and 1% of all particles with the shortest gravitational steps (10%dt, 1%dt),
    the particles that block timesteps make active alone."""
    rng = np.random.default_rng(1)
    measure = np.arange(len(pos)) if measure is None else measure
    ref, _ = direct_summation(pos, mass, eps, check, G=G)
    subsets = {"all": np.arange(len(pos)),
               "10%": np.sort(rng.choice(measure, len(measure) // 10, replace=False)),
               "1%": np.sort(rng.choice(measure, len(measure) // 100, replace=False))}
    if stepped:
        dt = gravity_timestep(evaluate(pos, mass, eps, G, SETTINGS["TreePM"])[0](None), eps)
        for f in (10, 100):
            subsets[f"{100 // f}%dt"] = np.sort(np.argsort(dt)[:len(pos) // f])
    for label, setting in SETTINGS.items():
        field, t_mesh = evaluate(pos, mass, eps, G, setting)
        acc = field(check)
        if bias:
            err = np.mean(np.sum((acc - ref) * pos[check], 1) / np.sum(ref * pos[check], 1))
            line = f"{name:12s} {label:16s} bias {err:+.1e}"
        else:
            e = np.linalg.norm(acc - ref, axis=1) / np.linalg.norm(ref, axis=1)
            line = f"{name:12s} {label:16s} rms {np.sqrt(np.mean(e ** 2)):.1e}"
        for sub, targets in subsets.items():
            field(targets)
            _, t = best_of(lambda: field(targets))
            line += f"  {sub} {1e6 * t / len(targets):5.1f}"
        print(line + " us/target" + (f"  (mesh {1e3 * t_mesh:.0f} ms)" if t_mesh else ""),
              flush=True)


def sphere(resolution):
    p, model = resolve({"setup": "zeldovich", "resolution": resolution, "gas": False,
                        "softening_fraction": 0.6})
    st = model.make_state(p)
    return st.pos, st.mass, st.soft / (1 + p["z_start"])


def plummer(n):
    """tests/test_gravity.py's clustered fixture at n particles."""
    rng = np.random.default_rng(11)
    r12 = np.random.default_rng(12)
    x = r12.random(n) * 50.0 ** 3 / (50.0 ** 2 + 1.0) ** 1.5
    r = (x ** (-2.0 / 3.0) - 1.0) ** -0.5
    d = r12.normal(size=(n, 3))
    pos = r[:, None] * d / np.linalg.norm(d, axis=1)[:, None]
    gas = rng.random(n) < 0.2
    mass = np.where(gas, 1.0, 4.0)
    return pos, mass / mass.sum(), np.where(gas, 0.005, 0.01)


def zoom_snapshot(path, z):
    with h5py.File(path) as f:
        p = f["PartType1"]
        return (p["Coordinates"][:], p["Masses"][:],
                p["Softening"][:] * min(1.0, 1.0 / (1.0 + z)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--plummer", type=float, nargs="*", default=[2e4])
    ap.add_argument("--zoom", action="store_true")
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    print(f"threads = {numba.get_num_threads()}; wall-clock microseconds per target (best of 3)")
    report("compile", *plummer(2000), 1.0, np.arange(100))
    for res in (16, 32):
        pos, mass, eps = sphere(res)
        r = np.linalg.norm(pos, axis=1)
        report(f"sphere {len(pos)}", pos, mass, eps, COSMO.G, np.flatnonzero(r < 0.5 * r.max()),
               bias=True)
    for n in a.plummer:
        pos, mass, eps = plummer(int(n))
        sample = np.random.default_rng(0).choice(len(pos), N_SAMPLE, replace=False)
        report(f"plummer {len(pos)}", pos, mass, eps, 1.0, sample)
    if a.zoom:
        ics = Path("results/laptop/ics")
        check = ics / f"candidate_{json.loads((ics / 'halo.json').read_text())['candidate']}"
        for z, path in ((60.0, check / "particles_dm.h5"), (0.0, check / "run" / "final.h5")):
            pos, mass, eps = zoom_snapshot(path, z)
            fine = np.flatnonzero(mass == mass.min())
            sample = np.random.default_rng(0).choice(fine, N_SAMPLE, replace=False)
            report(f"zoom z={z:g}", pos, mass, eps, COSMO.G, sample, measure=fine, stepped=True)


if __name__ == "__main__":
    main()
