"""Paths, wildcards and the run table (config/scales/{scale}.yaml) shared by every rule file."""
import contextlib
import functools
import json
import os
from pathlib import Path

import jsonschema
import numpy as np
from snakemake.exceptions import WorkflowError

from solver import __version__ as SOLVER_VERSION
from solver.ics.build import check as zoom_check
from solver.ics.build import choose as choose_candidate
from solver.params import NUMBER, load_yaml

SCALE_SCHEMA = str(Path(workflow.basedir) / "workflow/schemas/scale.schema.yaml")
# one run folder: the contract path, plus Paramspace-style levels key~value beneath the scheme
RUN = "results/{scale}/idealized/{setup}/{scheme}{variant}"
# Athena++ reference solutions (resources/reference/README.md), relative to the repository root
REFERENCE = "resources/reference"
# the schemes the paper's idealised MHD figures compare (sec. 3: Figs 1-4; Appendix: Fig. A1)
MAP_SCHEMES = ["standard", "pm05_cleaned", "tp13_cleaned"]
A1_SCHEMES = ["pm05_cleaned", "tp13_cleaned"]
MHD_FIGURES = {  # figure: the schemes it shows (those of config['schemes'] are run)
    "fig01_orszag_tang": MAP_SCHEMES,
    "fig02_orszag_tang_divb": MAP_SCHEMES,
    "fig03_blast": MAP_SCHEMES,
    "fig04_blast_divb": MAP_SCHEMES,
    "figA1_shocktube_1b": A1_SCHEMES,
}
# the zoom ICs (workflow/rules/ics.smk) and the cluster runs (workflow/rules/cosmo.smk)
ICS = "results/{scale}/ics"
COSMO_RUN = "results/{scale}/cosmo/{resolution}/{scheme}{variant}"
# the runs of the paper's sec. 4: the six schemes at standard, two at high (sec. 4.2)
COSMO_SCHEMES_ALL = ["standard", "control", "constant", "cleaned", "pm05_cleaned",
                     "tp13_cleaned"]
# the paper's cluster figures (sec. 4): figure -> (input name, resolution, schemes, table);
# one entry per input of the figure module's plot()
CLUSTER_FIGURES = {
    "fig05_cluster_maps": [("slices", "standard", ["control", "constant", "standard"],
                            "slices.h5")],
    "fig06_cluster_maps_cleaned": [("slices", "standard",
                                    ["cleaned", "pm05_cleaned", "tp13_cleaned"], "slices.h5")],
    "fig07_cluster_profiles": [("profiles", "standard", COSMO_SCHEMES_ALL, "profiles.csv")],
    "fig08_cluster_history": [("histories", "standard", COSMO_SCHEMES_ALL, "history.csv")],
    "fig09_cluster_maps_high": [("slices", "high", ["pm05_cleaned", "cleaned"], "slices.h5")],
    "fig10_resistivity_profiles": [
        ("standard", "standard", ["standard", "constant", "pm05_cleaned", "tp13_cleaned"],
         "profiles.csv"),
        ("high", "high", ["pm05_cleaned"], "profiles.csv")],
    "fig11_emission": [("maps", "high", ["cleaned"], "emission.h5"),
                       ("fits", "high", ["cleaned"], "emission_fit.csv")],
}
MAP_DEFAULTS = {"threads": 1, "resources": {"mem_mb": 2000, "runtime": 10}}


wildcard_constraints:
    scale="ci|laptop|paper",
    setup="[a-z0-9_]+",
    scheme="[a-z0-9_]+",
    variant="(/[A-Za-z_]+~[^/]+)*",


@contextlib.contextmanager
def config_errors(source):
    """Report a failed snakemake.utils.validate as one line naming the offending key."""
    try:
        yield
    except WorkflowError as e:
        err = e.__context__
        if not isinstance(err, jsonschema.ValidationError):
            raise
        key = "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in err.absolute_path)
        where = f" key '{key.lstrip('.')}' = {err.instance!r} is not allowed:" if key else ""
        raise WorkflowError(f"{source}:{where} {err.message}") from None


def coerce_numbers(value):
    """Read the strings in ``value`` (a config: dicts, lists, scalars) that are numbers
    (solver.params.NUMBER: '1e-6', '1.0e8', '2') as numbers, in place; other strings (scale
    and scheme names, paths) stay. Snakemake reads config/config.yaml as YAML 1.1 (`sigma: 1e-6`
    is the string '1e-6') and the values nested in --config as strings (sweep={sigma: [0.5]})."""
    if isinstance(value, dict):
        for k, v in value.items():
            value[k] = coerce_numbers(v)
    elif isinstance(value, list):
        value[:] = [coerce_numbers(v) for v in value]
    elif isinstance(value, str) and NUMBER.fullmatch(value):
        return int(value) if value.lstrip("+-").isdigit() else load_yaml(value)
    return value


@functools.cache
def scale_config(scale):
    """The validated scale file of ``scale``."""
    path = Path(f"config/scales/{scale}.yaml")
    if not path.exists():
        raise ValueError(f"config key 'scale' = {scale!r}: no file {path}; "
                         "allowed values: ci, laptop, paper")
    cfg = load_yaml(path.read_text())
    with config_errors(path):
        validate(cfg, SCALE_SCHEMA)
    if "zoom" in cfg:
        try:
            zoom_check(cfg["zoom"]["ics"])
        except ValueError as err:
            raise WorkflowError(f"{path}: {err}") from None
    return cfg


def run_entry(wc):
    """Parameters, threads and resources of the run in folder RUN.

    The setup's entry in the scale file, then each path level key~value beneath the scheme in
    turn: a level listed under the entry's `levels` brings its own params/threads/resources,
    any other sets params[key] = value (e.g. resolution~400, sigma~0.5); a sigma~ level (the
    sigma sweep's runs) brings also the entry's `sweep` params/threads/resources."""
    try:
        base = scale_config(wc.scale)["idealized"][wc.setup]
    except KeyError:
        raise ValueError(f"config/scales/{wc.scale}.yaml has no run of setup {wc.setup!r}") from None
    params = dict(base["params"])
    threads = base["threads"]
    resources = dict(base["resources"])
    for level in filter(None, wc.variant.split("/")):
        sub = base.get("levels", {}).get(level)
        if sub is None:
            key, value = level.split("~", 1)
            params[key] = load_yaml(value)
            sub = base.get("sweep", {}) if key == "sigma" else {}
        params.update(sub.get("params", {}))
        threads = sub.get("threads", threads)
        resources.update(sub.get("resources", {}))
    params = {"setup": wc.setup, "scheme": wc.scheme, **params}
    if wc.scheme != "hydro":
        params.setdefault("sigma", config["sigma"])
    return {"params": params, "threads": threads, "resources": resources}


def run_dir(scale, setup, scheme="hydro", levels=()):
    """The folder of a run; ``levels`` are the path levels key~value beneath the scheme."""
    return os.path.join(RUN.format(scale=scale, setup=setup, scheme=scheme, variant=""), *levels)


def sod_convergence_runs(wc):
    """final.h5 of the Sod L1 study: the 1D runs at each `convergence` resolution (the main run
    for its own resolution) and the 3D tube."""
    sod = scale_config(wc.scale)["idealized"]["sod"]
    main = sod["params"]["resolution"]
    dirs = [run_dir(wc.scale, "sod", levels=[] if n == main else [f"resolution~{n}"])
            for n in sod["convergence"]]
    return [f"{d}/final.h5" for d in dirs + [run_dir(wc.scale, "sod", levels=["dim~3"])]]


def configured(schemes):
    """The schemes of ``schemes`` that config['schemes'] runs, in the given order."""
    return [s for s in schemes if s in config["schemes"]]


def mhd_figures():
    """The idealised MHD figures with at least one of their schemes configured."""
    return [name for name, schemes in MHD_FIGURES.items() if configured(schemes)]


def map_entry(wc):
    """Pixels, threads and resources of the maps of a run (the setup's `maps` in the scale
    file)."""
    entry = scale_config(wc.scale)["idealized"][wc.setup]
    if "maps" not in entry:
        raise ValueError(f"config/scales/{wc.scale}.yaml: setup {wc.setup!r} has no `maps`")
    maps = entry["maps"]
    return {"pixels": maps["pixels"], "threads": maps.get("threads", MAP_DEFAULTS["threads"]),
            "resources": {**MAP_DEFAULTS["resources"], **maps.get("resources", {})}}


def scheme_files(pattern, schemes):
    """``pattern`` (with {scale} and {scheme}) for each configured scheme of ``schemes``."""
    return lambda wc: [pattern.format(scale=wc.scale, scheme=s) for s in configured(schemes)]


def zoom_entry(wc):
    return scale_config(wc.scale)["zoom"]


def zoom_run_entry(wc):
    """Parameters, threads and resources of the parent run or of a zoom's DM-only check run."""
    entry = zoom_entry(wc)["parent" if wc.stage == "parent" else "check"]
    name = "particles.h5" if wc.stage == "parent" else "particles_dm.h5"
    params = {"setup": "cosmological_ics", "scheme": "hydro",
              "ics_file": f"{ICS.format(scale=wc.scale)}/{wc.stage}/{name}",
              "z_start": zoom_entry(wc)["ics"]["z_start"], "z_end": 0.0,
              "output_redshifts": [0.0], **entry["params"]}
    return {"params": params, "threads": entry["threads"], "resources": entry["resources"]}


def chosen_candidate(wc):
    """The verdicts up to the first qualifying candidate (build.choose), its masks and its
    contamination table; each next candidate's zoom runs only once the one before has failed."""
    found = checkpoints.zoom_candidates.get(scale=wc.scale).output.candidates
    n = len(json.loads(Path(found).read_text()))
    verdicts = []
    for k in range(n):
        out = checkpoints.zoom_verdict.get(scale=wc.scale, k=k).output
        verdicts.append(out.verdict)
        try:
            chosen = choose_candidate([json.loads(Path(v).read_text()) for v in verdicts], n)
        except ValueError as err:
            raise WorkflowError(f"config/scales/{wc.scale}.yaml: {err}") from None
        if chosen is not None:
            return {"verdicts": verdicts, "masks": f"{ICS.format(scale=wc.scale)}/candidates",
                    "contamination": out.contamination}
    raise WorkflowError(f"config/scales/{wc.scale}.yaml: the selection run has no halo near "
                        f"the target")


def output_redshifts(z_max, n):
    """n + 1 redshifts from z_max to 0, evenly spaced in log10(1 + z) (Fig. 8)."""
    x = np.linspace(np.log10(1.0 + z_max), 0.0, n + 1)
    return [round(float(10.0 ** v - 1.0), 6) for v in x]


def cosmo_entry(wc):
    """Parameters, threads, resources and analysis settings of the cluster run in COSMO_RUN;
    path levels key~value beneath the scheme set params[key] = value (e.g. sigma~0.5)."""
    cosmo = scale_config(wc.scale)["cosmo"]
    res = cosmo["resolutions"][wc.resolution]
    params = {"setup": "cosmological_ics", "scheme": wc.scheme,
              "ics_file": f"{ICS.format(scale=wc.scale)}/{wc.resolution}/particles.h5",
              "z_start": scale_config(wc.scale)["zoom"]["ics"]["z_start"], "z_end": 0.0,
              "output_redshifts": output_redshifts(cosmo["z_outputs"], cosmo["n_outputs"]),
              "sigma": config["sigma"], **cosmo["params"], **res.get("params", {})}
    for level in filter(None, wc.variant.split("/")):
        key, value = level.split("~", 1)
        params[key] = load_yaml(value)
    return {"params": params, "threads": res["threads"], "resources": res["resources"],
            "analysis": cosmo["analysis"], "slices": cosmo["slices"],
            "emission": cosmo["emission"]}


def longest_first(wc):
    """Job priority of the zoom ICs and cluster runs: `high` before `standard` (longest
    processing time first). A high run costs about 3x a standard one (ci: 250 s against 90 s);
    started after the standard runs, the last one ran alone for the ci DAG's final 112 s."""
    return 1 if wc.resolution == "high" else 0


def cluster_figure_inputs(name):
    """The named inputs of a cluster figure: the tables of its configured schemes' runs."""
    return {arg: (lambda wc, r=res, sc=schemes, t=table: [
        f"{COSMO_RUN.format(scale=wc.scale, resolution=r, scheme=s, variant='')}/{t}"
        for s in configured(sc)]) for arg, res, schemes, table in CLUSTER_FIGURES[name]}


def cluster_figures():
    """The cluster figures with at least one scheme configured for each of their inputs and
    each input's resolution configured."""
    return [name for name, inputs in CLUSTER_FIGURES.items()
            if all(configured(schemes) and res in config["resolutions"]
                   for _, res, schemes, _ in inputs)]


SWEEP_SCHEME = "cleaned"


def sweep_runs(scale):
    """The file each (setup, sigma) of the sweep reads, in sweep_table's order; the cluster run
    at the main sigma is the main `cleaned` run."""
    files = []
    for setup in config["sweep"]["setups"]:
        for sigma in config["sweep"]["sigma"]:
            level = [f"sigma~{sigma}"]
            if setup == "orszag_tang":
                run = RUN.format(scale=scale, setup=setup, scheme=SWEEP_SCHEME, variant="")
                files.append(os.path.join(run, *level, "diagnostics.csv"))
            else:
                run = COSMO_RUN.format(scale=scale, resolution="standard", scheme=SWEEP_SCHEME,
                                       variant="")
                main = sigma == config["sigma"]
                files.append(os.path.join(run, *([] if main else level), "final.h5"))
    return files


def zoom_products(scale):
    """The configured resolutions' zoom ICs and the contamination table of the `standard`
    zoom."""
    return [*expand("results/{scale}/ics/{resolution}/particles.h5", scale=scale,
                    resolution=config["resolutions"]),
            f"results/{scale}/ics/standard/contamination.csv"]


def claims_inputs(wc):
    """The files the scorecard reads (solver/analysis/claims.measure's names), for the
    configured schemes: the idealised MHD runs of Figs 1-4 and A1, the standard cluster runs'
    histories and profiles, the high runs' slices and profiles and the high Cleaned emission
    (if `high` is configured), and a snapshot of each resolution for its gas particle mass."""
    files = {}
    for s in configured(MAP_SCHEMES):
        files[f"ot_{s}"] = f"{run_dir(wc.scale, 'orszag_tang', s)}/final.h5"
        files[f"blast_{s}"] = f"{run_dir(wc.scale, 'blast', s)}/final.h5"
        files[f"st1b_{s}"] = f"{run_dir(wc.scale, 'shocktube_1b', s)}/shocktube_1b_profile.csv"
        if s != "standard":  # the cleaning-speed test: GCD+'s speed (claims.py)
            signal = run_dir(wc.scale, "blast", s, ["cleaning_speed~signal"])
            files[f"blast_{s}_signal"] = f"{signal}/final.h5"
    cluster = lambda res, s, name: (  # noqa: E731
        f"{COSMO_RUN.format(scale=wc.scale, resolution=res, scheme=s, variant='')}/{name}")
    for s in configured(COSMO_SCHEMES_ALL):
        files[f"history_{s}"] = cluster("standard", s, "history.csv")
        files[f"profiles_{s}"] = cluster("standard", s, "profiles.csv")
        files.setdefault("gas_mass_standard", cluster("standard", s, "final.h5"))
    if "high" not in config["resolutions"]:
        return files
    for s in configured(["cleaned", "pm05_cleaned"]):
        files[f"high_slices_{s}"] = cluster("high", s, "slices.h5")
        files[f"high_profiles_{s}"] = cluster("high", s, "profiles.csv")
        files.setdefault("gas_mass_high", cluster("high", s, "final.h5"))
    if configured(["cleaned"]):
        files["emission_maps"] = cluster("high", "cleaned", "emission.h5")
        files["emission_fits"] = cluster("high", "cleaned", "emission_fit.csv")
    return files


def figures(names):
    """The PDF and PNG of each figure at the configured scale."""
    return expand("results/{scale}/figures/{name}.{ext}", scale=config["scale"], name=names,
                  ext=["pdf", "png"])


def run_summary(scale):
    """The lines printed when the DAG has finished: where the figures, the report and the
    scorecard are, and the longest jobs (from their benchmark files)."""
    root = Path(f"results/{scale}")
    figures = sorted((root / "figures").glob("*.pdf"))
    lines = [f"Done: {len(figures)} figures (PDF and PNG) in {root / 'figures'}/",
             "Report: .venv/bin/snakemake --report report.html (every figure with its caption)"]
    claims = root / "claims.csv"
    if claims.exists():
        lines.append(f"Scorecard of the paper's claims: {claims}")
    jobs = []
    for tsv in root.rglob("benchmark.tsv"):
        rows = tsv.read_text().splitlines()
        if len(rows) > 1:
            jobs.append((float(rows[-1].split("\t")[0]), tsv.parent))
    if jobs:
        lines.append("Longest jobs (wall time): " + "; ".join(
            f"{path.relative_to(root)} {seconds / 60:.0f} min"
            for seconds, path in sorted(jobs, reverse=True)[:5]))
    return lines
