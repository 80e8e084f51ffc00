"""The laptop DM-only zoom check run (the zoom_run of results/laptop/ics/standard/particles_dm.h5,
z = 60 to 0) with each gravity setting, back to back in one process: wall time on the threads
given, CPU time (every thread: process_time), particle updates (every force evaluation, the
openings of intervals that reuse the closing gravity included), microseconds of wall per update,
and the z = 0 halo (M200, r200, centre) of the finest dark matter, so that speed and result are
read side by side.

    python benchmarks/bench_zoom_check.py [--threads 2] [--settings treepm tree-relative ...]

Settings: treepm (the defaults of the cosmological_ics setup: mesh 64, relative alpha 1e-3),
tree-relative (no mesh, alpha 1e-4: what the tree alone needs for a homogeneous-sphere bias near
1e-4, see bench_gravity.py), tree-geometric (no mesh, theta 0.7: the laptop scale's setting
before TreePM, biased). A short run first compiles the kernels, so no setting pays for it.
Make the initial conditions first: snakemake --cores 2 results/laptop/ics/standard/particles_dm.h5
"""
import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from solver.analysis.cluster import halo, read_run_snapshot
from solver.integrate import run
from solver.setups import resolve

ICS = Path("results/laptop/ics/standard/particles_dm.h5")
SETTINGS = {
    "treepm": {},
    "tree-relative": {"pm_mesh": 0, "opening_alpha": 1e-4},
    "tree-geometric": {"pm_mesh": 0, "opening_criterion": "geometric", "opening_angle": 0.7},
}


def check_run(extra, out, z_end=0.0):
    p, setup = resolve({"setup": "cosmological_ics", "ics_file": str(ICS), "z_end": z_end,
                        "output_redshifts": [z_end], **extra})
    t0, c0 = time.perf_counter(), time.process_time()
    state = run(p, out, setup.make_state, log=lambda *_: None)
    return state, time.perf_counter() - t0, time.process_time() - c0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    tmp = Path(tempfile.mkdtemp())
    try:
        for name in a.settings:  # compile every kernel the settings use
            check_run({**SETTINGS[name], "n_diagnostics": 2}, tmp / f"warm-{name}", z_end=58.0)
        print(f"{'setting':15s} {'wall s':>7s} {'CPU s':>7s} {'updates':>9s} {'us/update':>9s} "
              f"{'M200 Msun':>9s} {'r200 kpc':>8s}  centre (kpc)")
        for name in a.settings:
            _, wall, cpu = check_run(SETTINGS[name], tmp / name)
            updates = pd.read_csv(tmp / name / "diagnostics.csv")["n_updates"].iloc[-1]
            snap, z, _, cosmo = read_run_snapshot(tmp / name / "final.h5")
            centre, r200, m200 = halo(snap, z, cosmo)  # about the finest dark matter
            print(f"{name:15s} {wall:7.0f} {cpu:7.0f} {updates:9.3g} {1e6 * wall / updates:9.2f} "
                  f"{1e10 * m200:9.3g} {r200:8.0f}  {np.round(centre, 0)}", flush=True)
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
