"""The cosmological runs the scale files configure (config/scales/*.yaml), resolved over the
cosmological_ics setup's defaults as the runs will see them, for the tests that hold every
scale to the accuracy the physics tests establish (test_treepm.py: gravity; test_cosmological.py:
time steps)."""
from pathlib import Path

import yaml

from solver.setups import resolve

ROOT = Path(__file__).resolve().parents[1]


def cosmological_runs():
    """[(name, params)]: the parent run, the DM-only check and the cluster runs of each
    resolution, of every scale."""
    runs = []
    for scale in sorted((ROOT / "config" / "scales").glob("*.yaml")):
        cfg = yaml.safe_load(scale.read_text())
        entries = {"zoom parent": cfg["zoom"]["parent"]["params"],
                   "zoom check": cfg["zoom"]["check"]["params"]}
        for res, spec in cfg["cosmo"]["resolutions"].items():
            entries[f"cosmo {res}"] = {**cfg["cosmo"]["params"], **spec.get("params", {})}
        for name, params in entries.items():
            p, _ = resolve({"setup": "cosmological_ics", "ics_file": "unused.h5", **params})
            runs.append((f"{scale.stem} {name}", p))
    return runs


def distinct(keys):
    """[(names, {key: value})]: the runs grouped by their values of ``keys``, once per setting."""
    groups = {}
    for name, p in cosmological_runs():
        groups.setdefault(tuple((k, p[k]) for k in keys), []).append(name)
    return [(", ".join(names), dict(setting)) for setting, names in groups.items()]
