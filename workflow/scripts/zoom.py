"""Glue for the rules of workflow/rules/ics.smk: each calls its stage of solver/ics/build.py."""
import contextlib
import json
import shutil
from pathlib import Path

import numba
import numpy as np

from solver.cosmology import Cosmology
from solver.ics import build, cluster
from solver.io import atomic_path, write_table

sm = snakemake  # noqa: F821 (injected by Snakemake)
cosmo = Cosmology()
numba.set_num_threads(min(sm.threads, numba.config.NUMBA_NUM_THREADS))


def parent():
    cfg = dict(sm.params.ics)
    real, masks, state = build.parent(cfg, cosmo)
    build.write_ics(sm.output.particles, state, cosmo, cfg["z_start"], cfg)
    cluster.write_grafic(sm.output.grafic, real, masks, cosmo, cfg["z_start"])
    masses, counts = np.unique(state.mass, return_counts=True)
    print(f"selection run: {state.n} particles, {dict(zip(masses * 1e10, counts))} Msun")


def write_json(path, info):
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(info, indent=1))


def write_masks(path, masks):
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(f, *masks)


def read_masks(path):
    with np.load(path) as f:
        return [f[f"arr_{i}"] for i in range(len(f.files))]


def candidates():
    found = build.candidates(sm.input.final, dict(sm.params.ics), cosmo)
    Path(sm.output.masks).mkdir(parents=True, exist_ok=True)
    for k, (info, masks) in enumerate(found):
        write_masks(f"{sm.output.masks}/candidate_{k}.npz", masks)
    write_json(sm.output.candidates, [info for info, _ in found])
    print(json.dumps([info for info, _ in found]))


def write_zoom(resolution, masks, outputs):
    """The particle ICs with gas, without (``particles_dm``, if asked) and the GRAFIC levels."""
    cfg = dict(sm.params.ics)
    factors = cfg["factors"][resolution]
    for gas, out in ((True, outputs.get("particles")), (False, outputs.get("particles_dm"))):
        if out is None:
            continue
        real, level_masks, state = build.zoom_ics(cfg, masks, factors, cosmo, gas=gas)
        build.write_ics(out, state, cosmo, cfg["z_start"], cfg)
        masses, counts = np.unique(state.mass[state.n_gas:], return_counts=True)
        print(f"{out}: {state.n_gas} gas, dark matter {dict(zip(masses * 1e10, counts))} Msun")
    if "grafic" in outputs:
        cluster.write_grafic(outputs["grafic"], real, level_masks, cosmo, cfg["z_start"])


def candidate_ics():
    masks = read_masks(f"{sm.input.masks}/candidate_{sm.wildcards.k}.npz")
    write_zoom("standard", masks, {"particles_dm": sm.output.particles_dm})


def candidate_verdict():
    v = build.verdict(sm.input.final, dict(sm.params.ics), cosmo)
    info = json.loads(Path(sm.input.candidates).read_text())[int(sm.wildcards.k)]
    write_json(sm.output.verdict, {"candidate": int(sm.wildcards.k), "parent": info, **v})
    write_table(sm.output.contamination, build.contamination(sm.input.final, cosmo))
    print(json.dumps(v))


def halo():
    """halo.json: the chosen candidate (its parent halo and its zoom's z = 0 halo) and every
    candidate tried; masks.npz and the standard zoom's contamination table are the chosen's."""
    verdicts = [json.loads(Path(p).read_text()) for p in sm.input.verdicts]
    chosen = verdicts[-1]
    info = {**chosen["parent"], "candidate": chosen["candidate"],
            "zoom_m200_msun": chosen["m200_msun"], "zoom_r200_kpc": chosen["r200_kpc"],
            "zoom_centre_kpc": chosen["centre_kpc"],
            "tried": [{"candidate": v["candidate"], "parent_m200_msun": v["parent"]["m200_msun"],
                       "parent_n200": v["parent"]["n200"], "zoom_m200_msun": v["m200_msun"],
                       "n_low_res": v["n_low_res"], "qualifies": v["qualifies"],
                       "reason": v["reason"]} for v in verdicts]}
    masks = read_masks(f"{sm.input.masks}/candidate_{chosen['candidate']}.npz")
    write_masks(sm.output.masks, masks)
    write_json(sm.output.halo, info)
    shutil.copyfile(sm.input.contamination, sm.output.contamination)
    print(json.dumps(info, indent=1))


def ics():
    write_zoom(sm.wildcards.resolution, read_masks(sm.input.masks), dict(sm.output.items()))


STAGES = {"zoom_parent": parent, "zoom_candidates": candidates,
          "zoom_candidate_ics": candidate_ics, "zoom_verdict": candidate_verdict,
          "zoom_halo": halo, "zoom_ics": ics}
with open(sm.log[0], "w") as log, contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
    STAGES[sm.rule]()
