"""Paper-scale cost projection: the CPU time per particle update of a cosmological TreePM +
SPMHD step measured at three particle numbers spanning 10x, fitted as a + b ln N (flat at the
largest run's cost if the fit falls with N), and the CPU-hours it projects for the paper-scale
parent, standard and high runs.

    python benchmarks/bench_cost_projection.py [--threads 2]

The measured runs: the zeldovich setup's expanding sphere of dark matter and gas (scheme cleaned,
seed field, the cosmological defaults: TreePM with a 64^3 mesh; the paper scale's 256^3 mesh
costs ~3 s per PM step more, ~0.5 CPU-hours a run) from z = 60 to 30, at 16, 24 and 34 cells
across. CPU time counts every thread (process_time). The projection multiplies, per run:
    particle numbers of config/scales/paper.yaml's ICs: the parent sphere's lattice points, and
        for a zoom the parent cells of the refinement regions of the laptop zoom
        (results/laptop/ics/masks.npz) on the paper's grid: each laptop cell of 100 Mpc/h / 32
        is 4^3 cells of the paper's 200 Mpc/h / 256, with the paper scale's mask_dilation
        margin (one paper cell) added; refined to 8x and 64x lower masses (high: 512x), gas
        beside the finest dark matter. An upper estimate: a mask drawn on the paper's finer
        grid hugs the Lagrangian region more closely than the laptop's 4.3 Mpc cells;
    updates per particle of the laptop runs of the same kind (their diagnostics.csv: the parent
        and check runs in results/laptop/ics, the cluster runs in results/laptop/cosmo), which
        the paper's runs share (the same timestep criteria, ln a range and max step);
    the fitted cost at the run's particle number.
Beside each projection: the CPU per update the laptop run itself took (its benchmark.tsv), a
check of the sphere's figure on the clustered matter of a whole run (the code version of the
laptop run, which may be older than the sphere's), and the CPU-hours at that cost. A resumed
run's benchmark.tsv covers only its last job: its CPU time is divided by the updates made after
that job started (diagnostics.csv's wall_seconds, cumulative over resumes). The high entry takes
the first finished of the Cleaned and PM05 cleaned runs.
"""
import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
import pandas as pd
import yaml

from solver.ics import zoom
from solver.integrate import run
from solver.setups import resolve

LAPTOP = Path("results/laptop")


def cost_per_update(resolution):
    """(N, CPU microseconds per particle update) of the sphere from z = 60 to 30."""
    user = {"setup": "zeldovich", "resolution": resolution, "scheme": "cleaned",
            "B_comoving_gauss": 1e-11, "softening_fraction": 0.05, "z_end": 30.0,
            "output_redshifts": [30.0], "n_diagnostics": 20}
    p, setup = resolve(user)
    out = tempfile.mkdtemp()
    try:
        c0 = time.process_time()
        state = run(p, out, setup.make_state, log=lambda *_: None)
        cpu = time.process_time() - c0
        updates = pd.read_csv(Path(out) / "diagnostics.csv")["n_updates"].iloc[-1]
    finally:
        shutil.rmtree(out)
    return state.n, 1e6 * cpu / updates


def updates_per_particle(path):
    d = pd.read_csv(path / "diagnostics.csv") if (path / "diagnostics.csv").exists() else None
    if d is None:
        return None
    import h5py
    with h5py.File(path / "final.h5") as f:
        n = int(np.sum(f["Header"].attrs["NumPart_Total"]))
    return d["n_updates"].iloc[-1] / n


def measured_cost(path):
    """CPU microseconds per particle update of a finished laptop run (Snakemake's
    benchmark.tsv: the cpu_time of its last job, over the updates made since that job started),
    or None: the check of the sphere's figure on the clustered matter the projection is for."""
    bench, diag = path / "benchmark.tsv", path / "diagnostics.csv"
    if not (bench.exists() and diag.exists()):
        return None
    job = pd.read_csv(bench, sep="\t").iloc[-1]
    d = pd.read_csv(diag)
    start = d["wall_seconds"].iloc[-1] - job["s"]  # wall_seconds: cumulative over resumes
    before = d["n_updates"][d["wall_seconds"] <= start]
    updates = d["n_updates"].iloc[-1] - (before.iloc[-1] if len(before) else 0)
    return 1e6 * job["cpu_time"] / updates


def paper_particles():
    """(parent, standard, high) particle numbers (gas included) of the paper-scale ICs."""
    cfg = yaml.safe_load(Path("config/scales/paper.yaml").read_text())["zoom"]["ics"]
    n = cfg["n_parent"]
    c = np.arange(n) + 0.5 - n / 2
    x, y = np.meshgrid(c, c, indexing="ij")
    parent = int(sum(np.count_nonzero(x ** 2 + y ** 2 + z ** 2 < (n / 2) ** 2) for z in c))
    lap = yaml.safe_load(Path("config/scales/laptop.yaml").read_text())["zoom"]["ics"]
    ratio = cfg["n_parent"] / cfg["box_mpc_h"] / (lap["n_parent"] / lap["box_mpc_h"])
    k = round(ratio)
    if k < 1 or abs(ratio - k) > 1e-9:
        raise ValueError(f"the paper grid's cells per laptop cell, {ratio}, is not an integer")
    with np.load(LAPTOP / "ics/masks.npz") as f:
        outer, inner = (int(zoom.with_margin(m.repeat(k, 0).repeat(k, 1).repeat(k, 2),
                                             cfg["mask_dilation"]).sum())
                        for m in (f["arr_0"], f["arr_1"]))
    counts = {}
    for res, (f1, f2) in cfg["factors"].items():  # refinement factors of the parent spacing
        level1 = (outer - inner) * f1 ** 3
        finest = inner * f2 ** 3
        counts[res] = int(parent - outer + level1 + 2 * finest)
    return parent, counts["standard"], counts["high"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    numba.set_num_threads(a.threads)
    cost_per_update(8)  # compile
    points = [cost_per_update(r) for r in (16, 24, 34)]
    print(f"threads = {numba.get_num_threads()}; CPU time per particle update (all threads):")
    for n, us in points:
        print(f"  N = {n:7d}  {us:6.2f} us")
    b, a0 = np.polyfit(np.log([p[0] for p in points]), [p[1] for p in points], 1)
    if b < 0:  # per-step overheads dominate the smallest run: the largest one's cost, flat
        b, a0 = 0.0, points[-1][1]
    runs = {"parent": (LAPTOP / "ics/parent/run", 0),
            "standard": (LAPTOP / "cosmo/standard/cleaned", 1),
            "high": (next((p for p in (LAPTOP / "cosmo/high/cleaned",
                                       LAPTOP / "cosmo/high/pm05_cleaned")
                           if (p / "final.h5").exists()), LAPTOP / "cosmo/high/cleaned"), 2)}
    numbers = paper_particles()
    print(f"fit: {a0:.2f} + {b:.2f} ln N us; paper-scale projection:")
    for name, (path, k) in runs.items():
        upp = updates_per_particle(path)
        if upp is None:
            print(f"  {name:8s} N = {numbers[k]:.3g}: no laptop run in {path} for its updates")
            continue
        us = a0 + b * np.log(numbers[k])
        hours = numbers[k] * upp * us * 1e-6 / 3600
        seen = measured_cost(path)
        seen = "" if seen is None else (f"  ({path.relative_to(LAPTOP)}: {seen:.1f} us/update, "
                                        f"{hours * seen / us:.0f} CPU-hours at that cost)")
        print(f"  {name:8s} N = {numbers[k]:.3g}  {upp:6.0f} updates/particle (laptop)  "
              f"{us:5.1f} us/update  {hours:8.0f} CPU-hours{seen}")


if __name__ == "__main__":
    main()
